// Files in and out of the tool: the names a scenario may carry (they become directory names),
// bounded reads of input files, atomic writes of output files and the preparation of a run's
// output directory. docs/outputs.md and docs/scenario-format.md describe the rules.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "cotrans/common/text.hpp"

namespace cotrans {

/// Largest scenario file read (1 MiB; the shipped ones are a few KiB).
inline constexpr std::uintmax_t kMaxScenarioFileBytes = std::uintmax_t{1} << 20;
/// Largest trajectory.csv `cotrans render` reads (1 GiB: far more than a 60 s run writes,
/// docs/measurements.md).
inline constexpr std::uintmax_t kMaxTrajectoryCsvBytes = std::uintmax_t{1} << 30;

/// Throws std::invalid_argument "<field>: <problem>" when nameProblem(name) is not empty.
void validateName(std::string_view name, const std::string& field);

/// Strict decimal number, as in a CSV field or on the command line:
/// [+-]digits[.digits][e[+-]digits] (digits on at least one side of the point). Hexadecimal, inf,
/// nan, blanks and trailing characters are refused, and so is a value that overflows a double.
/// Returns false then.
bool parseDecimal(std::string_view text, double& value);
/// Strict decimal integer [+-]digits in [lo, hi]; false otherwise.
bool parseInteger(std::string_view text, long long lo, long long hi, long long& value);

/// Reads a whole regular file of at most max_bytes bytes. Throws std::runtime_error naming the
/// file when it is missing, not a regular file (a directory, a FIFO, a device such as
/// /dev/zero), larger than max_bytes or unreadable; `what` says what the file is ("scenario
/// file").
std::string readBoundedFile(const std::filesystem::path& path, std::uintmax_t max_bytes,
                            const std::string& what);

/// Throws std::runtime_error naming the file unless it is a regular file of at most max_bytes.
void checkInputFile(const std::filesystem::path& path, std::uintmax_t max_bytes,
                    const std::string& what);

/// A file written under a temporary name in its directory and renamed onto `path` by
/// commit(): a reader never sees a half-written file, and a failed write leaves the previous
/// file (if any) as it was. Without commit() the temporary file is removed.
class AtomicFile {
 public:
  /// Creates the temporary file next to `path`; throws std::runtime_error naming `path`.
  explicit AtomicFile(std::filesystem::path path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();
  std::ostream& stream() { return out_; }
  /// Flushes, closes and renames the temporary file onto the path; throws std::runtime_error
  /// naming the path when any write failed.
  void commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `content` to `path` through an AtomicFile.
void writeFileAtomic(const std::filesystem::path& path, std::string_view content);

/// The files and directories a run writes into its output directory (top level): what
/// prepareOutputDir removes with `overwrite`. Figures (*.png written by plot_run.py) are the
/// names listed here; the render/ directory is removed only with the files cotrans render writes
/// in it.
bool isRunOutputName(const std::string& file_name);

/// Makes `dir` ready for a run's outputs, before the run: creates it (and its parents), refuses
/// a path that is not a directory, and checks that a file can be created, written and renamed
/// in it. A directory that holds anything is refused unless `overwrite`; then every file of
/// the list above (a previous run's outputs, also temporary files of an interrupted write) is
/// removed and other files are left alone. An output name that is taken by a directory or
/// another non-regular file is refused either way. `option` names the source of the path in
/// messages ("--out"). Throws std::invalid_argument (bad input: exit 2). Returns the removed
/// paths.
std::vector<std::filesystem::path> prepareOutputDir(const std::filesystem::path& dir,
                                                    bool overwrite, const std::string& option);

}  // namespace cotrans
