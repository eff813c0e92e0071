#pragma once
// Reading and writing scenario files (YAML). The format is documented in docs/formats.md.

#include <string>
#include <vector>

#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io {

/// Parses a scenario file. Unknown keys, wrong types and values that fail
/// Scenario::validate() are rejected with a message "PATH:LINE: key: problem". `pois:` may
/// name a POI file (io/poi_layer.hpp), relative to the scenario's folder, in the scenario's
/// `epsg:` CRS or reprojected to it; a 2-D point in it needs the scan for its height
/// (read_scenario_source and fill_poi_heights) and is refused here.
Result<Scenario> read_scenario(const std::string& path);

/// A scenario file whose POIs may be in a file of their own.
struct ScenarioSource {
  /// Validated when its POIs are inline; else without POIs and unvalidated, for the caller to
  /// read them (read_poi_layer), give 2-D ones their height and validate it.
  Scenario scenario;
  std::string pois_file;  ///< `pois:`'s file (with the scenario's folder); empty: inline
};
Result<ScenarioSource> read_scenario_source(const std::string& path);
/// Parses scenario text; `name` stands for the file in messages.
Result<Scenario> parse_scenario(const std::string& text, const std::string& name);
/// The scenario part of a file that holds more (a campaign file, io/campaign_io.hpp): the keys
/// in `extra_keys` are left to the caller, and the format may be `extra_format`. With
/// `pois_in_file`, `pois` may name a file instead of listing them: the scenario then comes back
/// without POIs and unvalidated, for the caller to read them (read_pois) and validate it.
struct ScenarioPart {
  std::vector<std::string> extra_keys;
  std::string extra_format;
  bool pois_in_file = false;
};
Result<Scenario> parse_scenario(const std::string& text, const std::string& name,
                                const ScenarioPart& part);

/// A POI file: `format: scantour-pois/1` (optional) and `pois:`, a list as a scenario's.
Result<std::vector<Poi>> read_pois(const std::string& path);

/// The scenario as YAML text, deterministic (shortest round-trip numbers).
std::string format_scenario(const Scenario& s, const std::string& comment = "");

/// The parts of format_scenario that other files hold too (a campaign file, docs/formats.md):
/// the `vehicle:`, `sensor:` and `map:` lines (flow mappings), and the `pois:` list.
std::string format_platform(const Scenario& s);
std::string format_pois(const std::vector<Poi>& pois);

}  // namespace scantour::io
