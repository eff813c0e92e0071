#pragma once
// The progress display of `scantour plan` (and a count of files for `dataset city`): frames
// redrawn in place (`\r`) only when stderr is a terminal; a line per stage otherwise, so that a
// log holds no frames. The text is never cut: on a terminal too narrow for it the bar is left
// out, and a text still too wide is written as a line of its own.

#include <cstddef>
#include <iosfwd>
#include <string>

#include "scantour/planner/plan.hpp"

namespace scantour::cli {

/// Whether stderr is a terminal (isatty), and its width in columns (0 when unknown).
bool stderr_is_terminal();
int stderr_columns();

/// The text of one report: "[####      ] tour       40%, about 12 s left (round 3/500, best
/// 151.7)"; the estimate only where the planner gives one.
std::string progress_text(const planner::ProgressReport& r, bool bar = true);

class ProgressPrinter {
 public:
  /// `terminal`: draw frames; `columns`: the terminal's width (0: unknown, taken as 80).
  ProgressPrinter(std::ostream& out, bool terminal, int columns);
  /// Shows the report; always true (the display never cancels the plan).
  bool operator()(const planner::ProgressReport& r);
  /// Ends a frame left on the screen (after a failed or cancelled plan), so that what follows
  /// starts on a line of its own.
  void finish();

 private:
  std::ostream& out_;
  bool terminal_;
  int columns_;
  std::string stage_;       ///< the stage of the last line (not a terminal)
  std::size_t framed_ = 0;  ///< the width of the frame on the screen (a terminal); 0: none
};

}  // namespace scantour::cli
