#include "trajectory_csv.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <fmt/core.h>

#include "cotrans/io/files.hpp"

namespace cotrans::app {

namespace fs = std::filesystem;

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(',', start);
    out.push_back(line.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

NumericCsv::NumericCsv(const fs::path& path, std::uintmax_t max_bytes, const std::string& what)
    : path_(path) {
  // a regular file of bounded size, read line by line; every row checked
  checkInputFile(path, max_bytes, what);
  in_.open(path, std::ios::binary);
  if (!in_) throw std::runtime_error("cannot read '" + path.string() + "'");
  std::string line;
  if (!std::getline(in_, line) || line.empty())
    throw std::runtime_error(path.string() + ":1: header line expected");
  head_ = splitCsv(line);
  last_ordered_ = -std::numeric_limits<double>::infinity();
}

std::optional<std::size_t> NumericCsv::findColumn(const std::string& name) const {
  const auto it = std::find(head_.begin(), head_.end(), name);
  if (it == head_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - head_.begin());
}

std::size_t NumericCsv::column(const std::string& name) const {
  const std::optional<std::size_t> c = findColumn(name);
  if (!c) throw std::runtime_error(path_.string() + ":1: no column '" + name + "'");
  return *c;
}

std::string NumericCsv::where() const {
  return path_.string() + ":" + std::to_string(line_no_) + ": ";
}

bool NumericCsv::next(std::vector<double>& v, std::optional<std::size_t> ordered) {
  std::string line;
  if (!std::getline(in_, line)) {
    if (in_.bad()) throw std::runtime_error("cannot read '" + path_.string() + "'");
    return false;
  }
  ++line_no_;
  const std::string at = where();
  const std::vector<std::string> fields = splitCsv(line);
  if (fields.size() != head_.size())
    throw std::runtime_error(at + std::to_string(head_.size()) + " fields expected (as in " +
                             "the header), got " + std::to_string(fields.size()));
  v.resize(fields.size());
  for (std::size_t k = 0; k < fields.size(); ++k)
    if (!parseDecimal(fields[k], v[k]))
      throw std::runtime_error(at + "column '" + head_[k] +
                               "': a finite decimal number expected, got '" +
                               fields[k].substr(0, 40) + "'");
  if (ordered) {
    const double t = v[*ordered];
    if (t < last_ordered_)
      throw std::runtime_error(at + head_[*ordered] + " decreases (" + fields[*ordered] +
                               " after " + fmt::format("{}", last_ordered_) + ")");
    last_ordered_ = t;
  }
  return true;
}

std::vector<std::vector<std::size_t>> jointColumns(const TeamModel& team, const NumericCsv& csv) {
  const int N = team.agents();
  std::vector<std::vector<std::size_t>> qcol(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < team.robots[static_cast<std::size_t>(i)].nq(); ++k)
      qcol[static_cast<std::size_t>(i)].push_back(csv.column(
          fmt::format("q{}_{}", i + 1, k + 1)));  // fmt: GCC 12 -Wrestrict false positive
  return qcol;
}

}  // namespace cotrans::app
