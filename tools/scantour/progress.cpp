// The progress display (progress.hpp).

#include "progress.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace scantour::cli {

bool stderr_is_terminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

int stderr_columns() {
  winsize w{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0) return w.ws_col;
  return 0;
}

std::string progress_text(const planner::ProgressReport& r, bool bar) {
  std::ostringstream line;
  if (bar) {
    const auto filled = static_cast<std::size_t>(std::clamp(r.fraction, 0.0, 1.0) * 20);
    line << "[" << std::string(filled, '#') << std::string(20 - filled, ' ') << "] ";
  }
  line << std::left << std::setw(10) << r.stage;
  std::string sep = " ";
  if (r.stage_fraction > 0.0) {
    line << sep << std::lround(100.0 * r.stage_fraction) << "%";
    sep = ", ";
  }
  if (r.seconds_left && std::isfinite(*r.seconds_left)) {
    line << sep << "about " << std::max(1L, std::lround(*r.seconds_left)) << " s left";
    sep = ", ";
  }
  if (!r.detail.empty()) line << " (" << r.detail << ")";
  std::string text = line.str();
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

ProgressPrinter::ProgressPrinter(std::ostream& out, bool terminal, int columns)
    : out_(out), terminal_(terminal), columns_(columns > 0 ? columns : 80) {}

bool ProgressPrinter::operator()(const planner::ProgressReport& r) {
  const bool done = r.fraction >= 1.0;
  if (!terminal_) {
    // A line as each stage starts (its share of the whole plan), and one at the end.
    if (r.stage == stage_ && !done) return true;
    stage_ = r.stage;
    out_ << "progress: " << std::setw(3) << std::lround(100.0 * std::clamp(r.fraction, 0.0, 1.0))
         << "% " << r.stage << "\n"
         << std::flush;
    return true;
  }
  const auto width = static_cast<std::size_t>(std::max(columns_ - 1, 20));
  std::string text = progress_text(r, true);
  if (text.size() > width) text = progress_text(r, false);
  if (text.size() > width) {
    // Too wide for a frame: a line of its own, whole.
    if (framed_) out_ << "\r" << std::string(framed_, ' ') << "\r";
    out_ << text << "\n" << std::flush;
    framed_ = 0;
    return true;
  }
  out_ << "\r" << text;
  if (framed_ > text.size()) out_ << std::string(framed_ - text.size(), ' ');
  framed_ = text.size();
  if (done) {
    out_ << "\n";
    framed_ = 0;
  }
  out_ << std::flush;
  return true;
}

void ProgressPrinter::finish() {
  if (terminal_ && framed_) out_ << "\n" << std::flush;
  framed_ = 0;
}

}  // namespace scantour::cli
