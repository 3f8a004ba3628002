#include "cotrans/comm/wire_size.hpp"

namespace cotrans {

namespace {

// a CDR stream's length: primitives aligned to their size from the payload's start
class CdrLength {
 public:
  void primitive(std::size_t size) {
    align(size);
    n_ += size;
  }
  // a uint32 length, then count elements of elem bytes (aligned when there is one)
  void sequence(std::size_t count, std::size_t elem) {
    primitive(4);
    if (count == 0) return;
    align(elem);
    n_ += count * elem;
  }
  std::size_t bytes() const { return n_; }

 private:
  void align(std::size_t a) { n_ = (n_ + a - 1) / a * a; }
  std::size_t n_ = 0;
};

template <class Nodes>
std::size_t values(const Nodes& nodes) {
  std::size_t n = 0;
  for (const auto& v : nodes) n += static_cast<std::size_t>(v.size());
  return n;
}

}  // namespace

std::size_t wireSize(const Prediction& p) {
  constexpr std::size_t kEncapsulation = 4;  // CDR_LE and the options
  CdrLength c;
  c.primitive(4);  // sender
  c.primitive(8);  // sequence_number
  c.primitive(4);  // sample
  c.primitive(8);  // stamp
  c.primitive(4);  // nq
  c.primitive(4);  // m
  c.sequence(values(p.q_hat), 8);
  c.sequence(values(p.qd_hat), 8);
  c.sequence(values(p.x_O), 8);
  c.sequence(values(p.v_O), 8);
  c.primitive(8);  // scenario_digest
  c.primitive(4);  // epoch
  c.sequence(p.configuration.live.size(), 4);
  c.sequence(p.configuration.passive.size(), 4);
  // Cyclone pads the payload to a multiple of 4 (the options say by how much)
  return kEncapsulation + (c.bytes() + 3) / 4 * 4;
}

}  // namespace cotrans
