#pragma once
// The counterpart of Gehrung et al.'s Tables 1 and 2 and Figure 3: on the cross-room and
// nine-rooms scenes, the paper's method, ours, and the exhaustive search (ground truth).

#include <string>

#include "scantour/core/status.hpp"

namespace scantour::planner {

struct PaperBenchOptions {
  std::string datasets_dir;  ///< where cross-room.ply and nine-rooms.ply live
  std::string out_dir;       ///< results JSON and pictures; empty: print only
  double exhaustive_seconds = 120.0;
  bool histogram = true;  ///< also enumerate every valid tour (no pruning) for Figure 3
  double histogram_seconds = 120.0;
};

/// Runs the study, prints the tables on stdout, writes paper_bench.json and the pictures.
Status run_paper_bench(const PaperBenchOptions& options);

}  // namespace scantour::planner
