#include "progress_line.hpp"

#include <sys/ioctl.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>

#include <fmt/core.h>

namespace cotrans::app {

namespace {

// "m:ss", or "h:mm:ss" from an hour on
std::string clockText(double s) {
  const long total = std::lround(std::max(0.0, s));
  const long h = total / 3600, m = (total / 60) % 60, sec = total % 60;
  if (h > 0) return fmt::format("{}:{:02}:{:02}", h, m, sec);
  return fmt::format("{}:{:02}", m, sec);
}

// the terminal's width, 80 when it cannot be asked
int terminalColumns(std::FILE* out) {
  winsize ws{};
  if (ioctl(fileno(out), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  return 80;
}

}  // namespace

ProgressLine::ProgressLine(bool enabled, std::FILE* out, Clock::duration min_interval)
    : enabled_(enabled), out_(out), min_interval_(min_interval), start_(Clock::now()) {}

std::string ProgressLine::format(const RunProgress& p, double elapsed_s) {
  std::string eta = "--:--";
  if (p.fraction > 0.0 && p.fraction < 1.0)
    eta = clockText(elapsed_s * (1.0 - p.fraction) / p.fraction);
  else if (p.fraction >= 1.0)
    eta = "0:00";
  return fmt::format("t = {:.2f} / {:.2f} s  {:5.1f}%  ETA {}  object error {:.2e} m, {:.2e} rad",
                     p.t, p.duration, 100.0 * p.fraction, eta, p.position_error_m,
                     p.orientation_error_rad);
}

void ProgressLine::update(const RunProgress& p) {
  if (!enabled_) return;
  const Clock::time_point now = Clock::now();
  const bool last = p.step >= p.steps;
  if (ever_drawn_ && !last && now - last_draw_ < min_interval_) return;
  last_draw_ = now;
  std::string text = format(p, std::chrono::duration<double>(now - start_).count());
  // one line that never wraps: a wrapped line cannot be redrawn with "\r"
  const auto width = static_cast<std::size_t>(std::max(10, terminalColumns(out_) - 1));
  if (text.size() > width) text.resize(width);
  std::fprintf(out_, "\r%s\033[K", text.c_str());
  std::fflush(out_);
  drawn_ = true;
  ever_drawn_ = true;
}

void ProgressLine::clear() {
  if (!enabled_ || !drawn_) return;
  std::fprintf(out_, "\r\033[K");
  std::fflush(out_);
  drawn_ = false;
}

void ProgressLine::finish() {
  if (!enabled_ || !drawn_) return;
  std::fprintf(out_, "\n");
  std::fflush(out_);
  drawn_ = false;
}

}  // namespace cotrans::app
