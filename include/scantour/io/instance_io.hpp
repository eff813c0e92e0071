#pragma once
// Tour instances from files: TSPLIB (TSP and ATSP; EUC_2D, ATT, GEO and EXPLICIT matrices in
// FULL_MATRIX, UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW and LOWER_DIAG_ROW form), GTSP-LIB (each
// cluster becomes a POI seen only by its nodes) and scantour's coverage JSON (docs/formats.md).

#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/status.hpp"
#include "scantour/core/visibility_matrix.hpp"

namespace scantour::io {

/// A matrix instance in the tour layer's numbering: node 0 is the start, candidates 1..n.
struct MatrixInstance {
  std::string name;
  std::string kind;                       ///< "tsp", "atsp", "gtsp", "coverage"
  std::vector<std::vector<double>> cost;  ///< (n + 1) x (n + 1)
  std::vector<Vec2d> positions;           ///< empty when the file gives no coordinates
  VisibilityMatrix visibility;            ///< rows: candidates 1..n
  /// For GTSP files, which have no depot: the nodes that may serve as the start (those of the
  /// smallest cluster); the instance above uses the first of them.
  std::vector<int> start_choices;
  /// The file's own node numbers of nodes 0..n (1-based for TSPLIB).
  std::vector<int> file_ids;
};

/// Reads any of the three formats (TSPLIB and GTSP-LIB by their keywords, coverage JSON by its
/// first non-blank character). Errors name the file and the line.
Result<MatrixInstance> read_instance(const std::string& path);
Result<MatrixInstance> parse_tsplib(const std::string& text, const std::string& name);
Result<MatrixInstance> parse_coverage_json(const std::string& text, const std::string& name);

}  // namespace scantour::io
