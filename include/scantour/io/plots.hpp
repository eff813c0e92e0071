#pragma once
// Charts (PNG) of numbers the library computes: the drawing stays in io/, the planner hands over
// plain numbers and writes the bytes it gets back.

#include <string>
#include <vector>

#include "scantour/core/status.hpp"

namespace scantour::io {

/// A histogram of tour costs (60 bins over the range of `costs`, `ours` and `paper`), with a red
/// line at `ours` and a blue one at `paper` (the paper's Figure 3e-f), titled `title`; 700 x 360
/// pixels. Returns the PNG file's bytes (deterministic for the same inputs); an error when
/// `costs` is empty or cairo cannot encode the picture.
Result<std::string> tour_cost_histogram_png(const std::vector<double>& costs, double ours,
                                            double paper, const std::string& title);

}  // namespace scantour::io
