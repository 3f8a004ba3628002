// Reading a finished run's CSV files (trajectory.csv, plans.csv) as `cotrans render` and
// `cotrans view` do: a regular file of bounded size, a header line, then rows each with the
// header's number of fields, every field a finite decimal number; a bad row throws
// std::runtime_error "<path>:<line>: ...".
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "cotrans/model/team_model.hpp"

namespace cotrans::app {

/// The comma-separated fields of one line.
std::vector<std::string> splitCsv(const std::string& line);

/// A numeric CSV file read row by row, every row checked.
class NumericCsv {
 public:
  /// Opens `path` (checkInputFile: a regular file of at most max_bytes; `what` names it in the
  /// message) and reads its header; throws std::runtime_error naming the file.
  NumericCsv(const std::filesystem::path& path, std::uintmax_t max_bytes, const std::string& what);
  /// The index of the column `name`; throws "<path>:1: no column 'name'".
  std::size_t column(const std::string& name) const;
  /// The index of the column `name`, none when the header has none.
  std::optional<std::size_t> findColumn(const std::string& name) const;
  /// Reads the next row into v (every field parsed); false at the end of the file. With
  /// `ordered`, throws unless that column never decreases from row to row.
  bool next(std::vector<double>& v, std::optional<std::size_t> ordered = std::nullopt);
  /// "<path>:<line>: " of the row last read.
  std::string where() const;
  const std::filesystem::path& path() const { return path_; }
  long rows() const { return line_no_ - 1; }

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::vector<std::string> head_;
  long line_no_ = 1;
  double last_ordered_ = 0.0;
};

/// The columns q<i>_<k> of every joint of every agent of the team (throws naming a missing one).
std::vector<std::vector<std::size_t>> jointColumns(const TeamModel& team, const NumericCsv& csv);

}  // namespace cotrans::app
