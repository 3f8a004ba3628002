#include "cotrans/io/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace cotrans {

namespace fs = std::filesystem;

namespace {

std::string quotedPath(const fs::path& p) {
  // appended, not "'" + s + "'": GCC 12 reports a false -Wrestrict on that
  std::string q(1, '\'');
  q += printable(p.string());
  q += '\'';
  return q;
}

const char* const kProbeName = ".cotrans-write-probe";

bool startsWith(const std::string& s, std::string_view p) {
  return s.size() >= p.size() && s.compare(0, p.size(), p) == 0;
}
bool endsWith(const std::string& s, std::string_view p) {
  return s.size() >= p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
}
// prefix + one or more digits + suffix
bool numbered(const std::string& s, std::string_view prefix, std::string_view suffix) {
  if (s.size() <= prefix.size() + suffix.size() || !startsWith(s, prefix) || !endsWith(s, suffix))
    return false;
  for (std::size_t k = prefix.size(); k < s.size() - suffix.size(); ++k)
    if (s[k] < '0' || s[k] > '9') return false;
  return true;
}

bool isFixedOutputName(const std::string& n) {
  static const char* const fixed[] = {"summary.json",
                                      "trajectory.csv",
                                      "solves.csv",
                                      "scenario.yaml",
                                      "plot_run.py",
                                      "object_states.png",
                                      "obstacle_function.png",
                                      "path_top.png",
                                      "path_side.png",
                                      "clearance.png",
                                      "margins.png",
                                      "render_frames.csv",
                                      "render_run.py",
                                      "bench.json",
                                      "plans.csv",
                                      "view.html",
                                      "scaling.csv",
                                      "scaling.json",
                                      "scaling.png",
                                      "plot_scaling.py"};
  for (const char* f : fixed)
    if (n == f) return true;
  return numbered(n, "errors_agent", ".png") || numbered(n, "inputs_agent", ".png");
}

// what `cotrans render` writes into render/ (render_run.py): key frames, the videos and the
// frames/ directory of the video's frames
bool isRenderOutputName(const std::string& n) {
  return numbered(n, "keyframe_", ".png") || n == "run.mp4" || n == "run.gif" ||
         numbered(n, "frame_", ".png");
}

void removeFile(const fs::path& p, const std::string& option, std::vector<fs::path>& removed) {
  std::error_code ec;
  fs::remove(p, ec);
  if (ec)
    throw std::invalid_argument(option + ": cannot remove the previous output " + quotedPath(p) +
                                ": " + ec.message());
  removed.push_back(p);
}

// render/ and render/frames/: our files inside, then the directory when nothing else is left
void removeRenderDir(const fs::path& d, const std::string& option, std::vector<fs::path>& removed) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(d, ec)) {
    const std::string n = e.path().filename().string();
    const fs::file_status st = e.symlink_status();
    if (n == "frames" && fs::is_directory(st))
      removeRenderDir(e.path(), option, removed);
    else if (isRenderOutputName(n) && !fs::is_directory(st))
      removeFile(e.path(), option, removed);
  }
  if (ec)
    throw std::invalid_argument(option + ": cannot list " + quotedPath(d) + ": " + ec.message());
  if (fs::is_empty(d, ec) && !ec) removeFile(d, option, removed);
}

std::atomic<unsigned> g_tmp_counter{0};

}  // namespace

bool parseDecimal(std::string_view t, double& value) {
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t s = i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i;
    return i - s;
  };
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  const std::size_t start = i;
  std::size_t n = digits();
  if (i < t.size() && t[i] == '.') {
    ++i;
    n += digits();
  }
  if (n == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  if (i != t.size()) return false;
  // from_chars takes no '+': the sign is applied here
  double v = 0.0;
  const char* first = t.data() + start;
  const std::from_chars_result r = std::from_chars(first, t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v)) return false;
  value = t[0] == '-' ? -v : v;
  return true;
}

bool parseInteger(std::string_view t, long long lo, long long hi, long long& value) {
  std::size_t start = 0;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) start = 1;
  if (start == t.size()) return false;
  for (std::size_t k = start; k < t.size(); ++k)
    if (t[k] < '0' || t[k] > '9') return false;
  long long v = 0;
  // from_chars reads '-' but not '+'
  const char* first = t.data() + (t[0] == '+' ? 1 : 0);
  const std::from_chars_result r = std::from_chars(first, t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size() || v < lo || v > hi) return false;
  value = v;
  return true;
}

void validateName(std::string_view name, const std::string& field) {
  const std::string p = nameProblem(name);
  if (!p.empty()) throw std::invalid_argument(field + ": " + p);
}

void checkInputFile(const fs::path& path, std::uintmax_t max_bytes, const std::string& what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw std::runtime_error(quotedPath(path) + ": cannot open the " + what +
                             (ec ? ": " + ec.message() : std::string(": no such file")));
  if (!fs::is_regular_file(st))
    throw std::runtime_error(quotedPath(path) + ": the " + what + " is not a regular file" +
                             (fs::is_directory(st) ? " (a directory)" : ""));
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw std::runtime_error(quotedPath(path) + ": cannot read the " + what);
  if (size > max_bytes)
    throw std::runtime_error(quotedPath(path) + ": the " + what + " is " + std::to_string(size) +
                             " bytes, more than the limit of " + std::to_string(max_bytes));
}

std::string readBoundedFile(const fs::path& path, std::uintmax_t max_bytes,
                            const std::string& what) {
  checkInputFile(path, max_bytes, what);
  // O_NONBLOCK: should the path have become a FIFO since the check, open does not wait
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0)
    throw std::runtime_error(quotedPath(path) + ": cannot open the " + what + ": " +
                             std::strerror(errno));
  struct stat sb {};
  if (::fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
    ::close(fd);
    throw std::runtime_error(quotedPath(path) + ": the " + what + " is not a regular file");
  }
  std::string data;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(quotedPath(path) + ": cannot read the " + what + ": " +
                               std::strerror(err));
    }
    if (n == 0) break;
    data.append(buf, static_cast<std::size_t>(n));
    if (data.size() > max_bytes) {  // it grew after the check
      ::close(fd);
      throw std::runtime_error(quotedPath(path) + ": the " + what + " is more than the limit of " +
                               std::to_string(max_bytes) + " bytes");
    }
  }
  ::close(fd);
  return data;
}

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  const fs::path dir = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  for (int attempt = 0;; ++attempt) {
    // built by appending (GCC 12's -Wrestrict false positive on "." + s + ...)
    std::string name = ".";
    name += path_.filename().string();
    name += ".tmp-";
    name += std::to_string(::getpid());
    name += '-';
    name += std::to_string(g_tmp_counter++);
    tmp_ = dir / name;
    // O_EXCL: never a file someone else has; mode 0666 less the umask, as any new file
    const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      break;
    }
    if (errno != EEXIST || attempt > 100)
      throw std::runtime_error("cannot write " + quotedPath(path_) + ": " + std::strerror(errno));
  }
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    std::error_code ec;
    fs::remove(tmp_, ec);
    throw std::runtime_error("cannot write " + quotedPath(path_));
  }
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) throw std::runtime_error("error writing " + quotedPath(path_));
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec) throw std::runtime_error("cannot write " + quotedPath(path_) + ": " + ec.message());
  committed_ = true;
}

void writeFileAtomic(const fs::path& path, std::string_view content) {
  AtomicFile f(path);
  f.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  f.commit();
}

bool isRunOutputName(const std::string& n) {
  if (isFixedOutputName(n) || n == "render" || n == kProbeName) return true;
  // temporary files of AtomicFile: .<output name>.tmp-<pid>-<counter>
  const std::size_t k = n.find(".tmp-");
  return n.size() > 1 && n[0] == '.' && k != std::string::npos &&
         (isFixedOutputName(n.substr(1, k - 1)) || n.substr(1, k - 1) == kProbeName);
}

std::vector<fs::path> prepareOutputDir(const fs::path& dir, bool overwrite,
                                       const std::string& option) {
  const std::string where = option + " " + quotedPath(dir);
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw std::invalid_argument(where + ": exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw std::invalid_argument(where + ": cannot create the directory: " + ec.message());
  std::vector<fs::directory_entry> entries;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) entries.push_back(e);
  if (ec) throw std::invalid_argument(where + ": cannot list the directory: " + ec.message());
  if (!entries.empty() && !overwrite) {
    std::string names;
    for (std::size_t k = 0; k < entries.size() && k < 5; ++k)
      names += (k ? ", " : "") + printable(entries[k].path().filename().string());
    if (entries.size() > 5) names += ", ...";
    throw std::invalid_argument(where + ": the directory is not empty (" + names +
                                "); pass --overwrite to replace the outputs of a previous run "
                                "there, or choose a new or empty directory");
  }
  for (const fs::directory_entry& e : entries) {
    const std::string n = e.path().filename().string();
    if (!isRunOutputName(n)) continue;
    const fs::file_status s = e.symlink_status();
    if (n == "render" ? !fs::is_directory(s) : fs::is_directory(s))
      throw std::invalid_argument(where + ": " + quotedPath(e.path()) +
                                  " is in the way of an output of the run (" +
                                  (fs::is_directory(s) ? "a directory" : "not a directory") +
                                  "); remove it or choose another directory");
    if (!fs::is_regular_file(s) && !fs::is_symlink(s) && !fs::is_directory(s))
      throw std::invalid_argument(where + ": " + quotedPath(e.path()) +
                                  " is not a regular file; remove it or choose another directory");
  }
  // write probe: a file can be created, written and renamed here
  try {
    writeFileAtomic(dir / kProbeName, "cotrans write probe\n");
  } catch (const std::exception& e) {
    throw std::invalid_argument(where + ": the directory is not writable (" + e.what() + ")");
  }
  fs::remove(dir / kProbeName, ec);
  std::vector<fs::path> removed;
  for (const fs::directory_entry& e : entries) {
    const std::string n = e.path().filename().string();
    if (!isRunOutputName(n) || n == kProbeName) continue;
    if (n == "render")
      removeRenderDir(e.path(), option, removed);
    else
      removeFile(e.path(), option, removed);
  }
  return removed;
}

}  // namespace cotrans
