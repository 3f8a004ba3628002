#include "cotrans/agent/plan_keeper.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace cotrans {

bool PlanKeeper::keep(int sample, std::vector<VecT<double>> inputs) {
  if (sample <= sample_) return false;
  sample_ = sample;
  inputs_ = std::move(inputs);
  return true;
}

const VecT<double>* PlanKeeper::inputAt(int j) const {
  if (sample_ < 0 || j < sample_) return nullptr;
  const auto k = static_cast<std::size_t>(j - sample_);
  return k < inputs_.size() ? &inputs_[k] : nullptr;
}

int PlanKeeper::remaining(int j) const {
  if (sample_ < 0 || j < sample_) return 0;
  const int left = static_cast<int>(inputs_.size()) - (j - sample_);
  return left > 0 ? left : 0;
}

void PlanKeeper::clear() {
  sample_ = -1;
  inputs_.clear();
}

std::vector<double> flattenInputs(const std::vector<VecT<double>>& inputs) {
  std::vector<double> flat;
  for (const VecT<double>& u : inputs) flat.insert(flat.end(), u.data(), u.data() + u.size());
  return flat;
}

std::vector<VecT<double>> unflattenInputs(const std::vector<double>& flat, int m) {
  if (m <= 0 || flat.size() % static_cast<std::size_t>(m) != 0)
    throw std::invalid_argument("planned inputs: " + std::to_string(flat.size()) +
                                " entries, a multiple of m = " + std::to_string(m) + " expected");
  std::vector<VecT<double>> inputs;
  for (std::size_t k = 0; k < flat.size(); k += static_cast<std::size_t>(m))
    inputs.push_back(Eigen::Map<const Eigen::VectorXd>(flat.data() + k, m));
  return inputs;
}

}  // namespace cotrans
