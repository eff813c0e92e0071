#pragma once
// A scenario completed from the files around it (docs/formats.md, "POI layers" and "The scan's
// CRS"): the scan's CRS (a LAS file's GeoKeys or WKT), and POIs from a file of their own,
// reprojected to the scan's CRS, with 2-D points given their height from the scan.

#include <string>
#include <vector>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"

namespace scantour::planner {

struct ScenarioInputs {
  std::string scenario_file;  ///< names the scenario in messages
  /// The POI file (io::read_poi_layer reads it); empty: the scenario's POIs as they are.
  std::string pois_file;
  /// The scan; empty: none (a plan from stored stages), and 2-D POIs are refused.
  std::string scan;
  cloud::CleanOptions clean;  ///< the points a 2-D POI's height is taken from: the cleaned scan
  /// A scan held in memory instead of a file (scan frame, x0 y0 z0 x1 ...; the Python module's
  /// arrays): 2-D POIs take their heights from these points when `scan` is empty. Not owned.
  const std::vector<double>* points = nullptr;
};

struct CompletedScenario {
  Scenario scenario;  ///< validated
  /// Something the user should know (the scan's CRS has no EPSG code, say).
  std::vector<std::string> warnings;
  /// The scenario differs from its file's text: POIs from a file, or the scan's EPSG code.
  bool changed = false;
};

/// Completes `scenario` (as read from `in.scenario_file`, its POIs possibly still to read).
Result<CompletedScenario> complete_scenario(Scenario scenario, const ScenarioInputs& in);

}  // namespace scantour::planner
