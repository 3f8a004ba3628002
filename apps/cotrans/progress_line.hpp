#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "cotrans/sim/closed_loop.hpp"

namespace cotrans::app {

/// The progress line of `cotrans run` on a terminal: one line on stderr, redrawn in place
/// ("\r", erased to its end) at most every min_interval, e.g.
///   t = 12.40 / 60.00 s  20.7%  ETA 0:41  object error 1.23e-01 m, 4.56e-02 rad
/// The ETA is the wall time left at the pace so far. Inactive (prints nothing) unless enabled.
class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;
  /// enabled: draw at all (stderr is a terminal and not --quiet).
  explicit ProgressLine(bool enabled, std::FILE* out = stderr,
                        Clock::duration min_interval = std::chrono::milliseconds(100));
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  ~ProgressLine() { finish(); }

  bool enabled() const { return enabled_; }
  /// Redraws the line with p (throttled; the last instant of the run is always drawn).
  void update(const RunProgress& p);
  /// Erases the line, so that another line (an event) can be printed; the next update redraws.
  void clear();
  /// Ends a drawn line with a newline (at the end of the run or when it was interrupted).
  void finish();

  /// The text of the line for p after `elapsed_s` wall seconds (no "\r", no escape sequence).
  static std::string format(const RunProgress& p, double elapsed_s);

 private:
  bool enabled_;
  std::FILE* out_;
  Clock::duration min_interval_;
  Clock::time_point start_, last_draw_{};
  bool drawn_ = false;  // a line is on the terminal, not ended
  bool ever_drawn_ = false;
};

}  // namespace cotrans::app
