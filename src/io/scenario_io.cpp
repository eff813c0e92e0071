#include "scantour/io/scenario_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "scantour/core/input_file.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/georef.hpp"
#include "scantour/io/poi_layer.hpp"

namespace scantour::io {
namespace {

/// Thrown inside this file only, turned into a Status at the boundary.
struct ParseError {
  std::string message;
};

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void fail(const YAML::Node& n, const std::string& key,
                         const std::string& what) const {
    std::string where = name_;
    if (n.IsDefined() && n.Mark().line >= 0) where += ":" + std::to_string(n.Mark().line + 1);
    // The file itself (no key): "FILE:1: the scenario must be ...", not "FILE:1: : must be".
    throw ParseError{where + ": " + (key.empty() ? std::string("the file ") : key + ": ") + what};
  }

  void only_keys(const YAML::Node& map, const std::string& key,
                 std::set<std::string> allowed) const {
    if (!map.IsMap())
      fail(map, key,
           key.empty() ? "must be YAML: a mapping of keys to values (`name: ...`, `pois: ...`)"
                       : "must be a mapping of keys to values");
    // yaml-cpp keeps every copy of a repeated key and finds the first: refuse the repetition,
    // naming the key and the line of both copies.
    std::map<std::string, int> line_of;
    for (const auto& kv : map) {
      const auto k = kv.first.as<std::string>();
      const int line = kv.first.Mark().line + 1;
      if (const auto [it, fresh] = line_of.emplace(k, line); !fresh)
        fail(kv.first, key.empty() ? k : key + "." + k,
             "is given twice (first on line " + std::to_string(it->second) +
                 "); YAML keys must be unique");
      if (!allowed.count(k)) {
        std::string known;
        for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
        fail(kv.first, key.empty() ? k : key + "." + k, "unknown key (known: " + known + ")");
      }
    }
  }

  double number(const YAML::Node& map, const std::string& parent, const std::string& k,
                std::optional<double> fallback) const {
    const std::string key = parent.empty() ? k : parent + "." + k;
    const YAML::Node n = map[k];
    if (!n.IsDefined()) {
      if (fallback) return *fallback;
      fail(map, key, "is required");
    }
    if (!n.IsScalar()) fail(n, key, "must be a number");
    const std::string text = n.Scalar();
    refuse_quoted(n, key, "a number");
    std::istringstream is(text);
    is.imbue(std::locale::classic());
    double v;
    is >> v;
    if (is.fail() || !is.eof()) {
      // yaml-cpp scalars such as .nan / .inf are numbers YAML allows; we reject them later.
      if (text == ".nan" || text == ".NaN" || text == "nan") return std::nan("");
      if (text == ".inf" || text == "inf") return INFINITY;
      if (text == "-.inf" || text == "-inf") return -INFINITY;
      fail(n, key, "'" + text + "' is not a number");
    }
    return v;
  }

  bool boolean(const YAML::Node& map, const std::string& parent, const std::string& k,
               bool fallback) const {
    const YAML::Node n = map[k];
    if (!n.IsDefined()) return fallback;
    bool v;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
      fail(n, parent + "." + k, "must be true or false");
    refuse_quoted(n, parent + "." + k, "true or false");
    return v;
  }

  /// Numbers and booleans are plain scalars: a quoted '7' or 'true' is a string in YAML (yaml-cpp
  /// would convert it all the same), and is refused rather than taken as what it spells.
  void refuse_quoted(const YAML::Node& n, const std::string& key, const char* what) const {
    if (n.Tag() == "!")
      fail(n, key,
           "'" + n.Scalar() + "' is a quoted string, not " + what + " (write it without quotes)");
  }

  std::string text(const YAML::Node& map, const std::string& key, const std::string& k) const {
    const YAML::Node n = map[k];
    if (!n.IsDefined()) fail(map, key, "is required");
    if (!n.IsScalar()) fail(n, key, "must be a string");
    return n.Scalar();
  }

  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

/// format, name, observe and epsg; the format may also be `other_format` when given.
void parse_header(const YAML::Node& root, const Reader& r, Scenario& s,
                  const std::string& other_format) {
  if (root["format"].IsDefined()) {
    const std::string f = r.text(root, "format", "format");
    if (f != "scantour-scenario/1" && (other_format.empty() || f != other_format))
      r.fail(root["format"], "format",
             "'" + f + "' is not '" +
                 (other_format.empty() ? "scantour-scenario/1" : other_format) + "'");
  }
  if (root["name"].IsDefined()) s.name = r.text(root, "name", "name");
  if (root["observe"].IsDefined()) {
    const std::string m = r.text(root, "observe", "observe");
    if (m == "stops") {
      s.observe = ObserveMode::kStops;
    } else if (m == "drive") {
      s.observe = ObserveMode::kDrive;
    } else {
      r.fail(root["observe"], "observe", "'" + m + "' is not 'stops' or 'drive'");
    }
  }
  if (root["epsg"].IsDefined() && !root["epsg"].IsNull()) {
    const double e = r.number(root, "", "epsg", std::nullopt);
    if (e != std::floor(e)) r.fail(root["epsg"], "epsg", "must be an integer EPSG code");
    s.epsg = static_cast<int>(std::clamp(e, -1.0, 1e7));
    // Checked here, where the file is known: the error names the file and its line.
    if (auto g = Georeference::from_epsg(*s.epsg); !g.ok())
      r.fail(root["epsg"], "epsg", g.status().message());
  }
}

void parse_start(const YAML::Node& root, const Reader& r, Scenario& s) {
  const YAML::Node start = root["start"];
  if (!start.IsDefined()) r.fail(root, "start", "is required (x, y, yaw)");
  r.only_keys(start, "start", {"x", "y", "yaw"});
  s.start = {r.number(start, "start", "x", std::nullopt),
             r.number(start, "start", "y", std::nullopt), r.number(start, "start", "yaw", 0.0)};
  // An angle: any finite value is taken, wrapped to (-pi, pi] (validate refuses NaN and inf).
  if (std::isfinite(s.start.yaw)) s.start.yaw = wrap_angle(s.start.yaw);
}

/// A vehicle's keys under `key` (vehicle, vehicles[1]), each defaulting to `d`'s.
void parse_vehicle_keys(const YAML::Node& v, const Reader& r, const std::string& key,
                        const VehicleParams& d, VehicleParams& vehicle) {
  vehicle.length = r.number(v, key, "length", d.length);
  vehicle.width = r.number(v, key, "width", d.width);
  vehicle.height = r.number(v, key, "height", d.height);
  vehicle.min_turning_radius = r.number(v, key, "min_turning_radius", d.min_turning_radius);
  vehicle.can_reverse = r.boolean(v, key, "can_reverse", d.can_reverse);
  vehicle.speed = r.number(v, key, "speed", d.speed);
  vehicle.max_reverse = d.max_reverse;
  if (v["max_reverse"].IsDefined())
    vehicle.max_reverse = r.number(v, key, "max_reverse", std::nullopt);
  vehicle.reverse_cost = r.number(v, key, "reverse_cost", d.reverse_cost);
}

const std::set<std::string> kVehicleKeys = {
    "length",      "width", "height",      "min_turning_radius",
    "can_reverse", "speed", "max_reverse", "reverse_cost"};

void parse_vehicle(const YAML::Node& v, const Reader& r, VehicleParams& vehicle) {
  r.only_keys(v, "vehicle", kVehicleKeys);
  parse_vehicle_keys(v, r, "vehicle", VehicleParams{}, vehicle);
}

/// A pose {x, y, yaw} under `key` (yaw 0 when not given, wrapped to (-pi, pi]).
Pose2 parse_pose(const YAML::Node& v, const Reader& r, const std::string& key) {
  r.only_keys(v, key, {"x", "y", "yaw"});
  Pose2 p{r.number(v, key, "x", std::nullopt), r.number(v, key, "y", std::nullopt),
          r.number(v, key, "yaw", 0.0)};
  if (std::isfinite(p.yaw)) p.yaw = wrap_angle(p.yaw);
  return p;
}

/// `vehicles: [{id, depot, end, max_shift_seconds, shifts, <vehicle keys>}]`: the vehicle keys
/// default to the scenario's `vehicle:` (validate() refuses one that differs, for now).
void parse_vehicles(const YAML::Node& list, const Reader& r, Scenario& s) {
  if (!list.IsSequence() || list.size() == 0)
    r.fail(list, "vehicles", "must be a non-empty list of {id, depot, max_shift_seconds, shifts}");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = "vehicles[" + std::to_string(i) + "]";
    const YAML::Node v = list[i];
    std::set<std::string> keys = kVehicleKeys;
    keys.insert({"id", "depot", "end", "max_shift_seconds", "shifts"});
    r.only_keys(v, key, keys);
    FleetVehicle f;
    f.id = r.text(v, key + ".id", "id");
    if (!v["depot"].IsDefined()) r.fail(v, key + ".depot", "is required (x, y, yaw)");
    f.depot = parse_pose(v["depot"], r, key + ".depot");
    if (v["end"].IsDefined()) f.end = parse_pose(v["end"], r, key + ".end");
    f.max_shift_seconds = r.number(v, key, "max_shift_seconds", std::nullopt);
    const double k = r.number(v, key, "shifts", 1.0);
    if (k != std::floor(k) || k < 1.0 || k > 10000.0)
      r.fail(v["shifts"], key + ".shifts", "must be a whole number from 1 to 10000");
    f.shifts = static_cast<int>(k);
    parse_vehicle_keys(v, r, key, s.vehicle, f.vehicle);
    s.vehicles.push_back(std::move(f));
  }
}

/// `end: start | anywhere`; a pose of its own is refused for now, naming what is read.
void parse_end(const YAML::Node& root, const Reader& r, Scenario& s) {
  const YAML::Node v = root["end"];
  if (v.IsMap())
    r.fail(v, "end",
           "a pose of its own is not supported yet; give 'anywhere' (an open route that ends at "
           "its last stop) or 'start' (back to the start, the default)");
  const std::string e = r.text(root, "end", "end");
  if (e == "start") {
    s.end = TourEnd::kStart;
  } else if (e == "anywhere") {
    s.end = TourEnd::kAnywhere;
  } else {
    r.fail(v, "end", "'" + e + "' is not 'start' or 'anywhere'");
  }
}

void parse_time(const YAML::Node& v, const Reader& r, TimeParams& time) {
  r.only_keys(v, "time",
              {"survey_speed", "transit_speed", "stop_seconds", "gear_change_seconds",
               "shift_overhead_seconds"});
  const TimeParams d;
  if (v["survey_speed"].IsDefined())
    time.survey_speed = r.number(v, "time", "survey_speed", std::nullopt);
  if (v["transit_speed"].IsDefined())
    time.transit_speed = r.number(v, "time", "transit_speed", std::nullopt);
  time.stop_seconds = r.number(v, "time", "stop_seconds", d.stop_seconds);
  time.gear_change_seconds = r.number(v, "time", "gear_change_seconds", d.gear_change_seconds);
  time.shift_overhead_seconds =
      r.number(v, "time", "shift_overhead_seconds", d.shift_overhead_seconds);
}

void parse_sensor(const YAML::Node& v, const Reader& r, SensorParams& sensor) {
  r.only_keys(
      v, "sensor",
      {"height", "max_range", "min_elevation", "max_elevation", "sample_spacing", "max_incidence",
       "max_point_spacing", "angular_resolution", "line_rate", "surface_tolerance"});
  SensorParams d;
  sensor.height = r.number(v, "sensor", "height", d.height);
  sensor.max_range = r.number(v, "sensor", "max_range", d.max_range);
  if (v["min_elevation"].IsDefined())
    sensor.min_elevation = r.number(v, "sensor", "min_elevation", std::nullopt);
  if (v["max_elevation"].IsDefined())
    sensor.max_elevation = r.number(v, "sensor", "max_elevation", std::nullopt);
  sensor.sample_spacing = r.number(v, "sensor", "sample_spacing", d.sample_spacing);
  if (v["max_incidence"].IsDefined())
    sensor.max_incidence = r.number(v, "sensor", "max_incidence", std::nullopt);
  if (v["max_point_spacing"].IsDefined())
    sensor.max_point_spacing = r.number(v, "sensor", "max_point_spacing", std::nullopt);
  sensor.angular_resolution = r.number(v, "sensor", "angular_resolution", d.angular_resolution);
  sensor.line_rate = r.number(v, "sensor", "line_rate", d.line_rate);
  if (v["surface_tolerance"].IsDefined())
    sensor.surface_tolerance = r.number(v, "sensor", "surface_tolerance", std::nullopt);
}

/// A list of three numbers, [x, y, z], under `key`.
Vec3d parse_triple(const YAML::Node& list, const Reader& r, const std::string& key) {
  YAML::Node m;
  m["x"] = list[0];
  m["y"] = list[1];
  m["z"] = list[2];
  return Vec3d(r.number(m, key, "x", std::nullopt), r.number(m, key, "y", std::nullopt),
               r.number(m, key, "z", std::nullopt));
}

void parse_map(const YAML::Node& v, const Reader& r, MapParams& map) {
  r.only_keys(v, "map",
              {"resolution", "max_ground_slope", "max_step", "fill_radius", "ground",
               "sensor_origin", "beam_spacing", "max_gap", "self_radius", "max_voxels"});
  MapParams d;
  map.resolution = r.number(v, "map", "resolution", d.resolution);
  map.max_ground_slope = r.number(v, "map", "max_ground_slope", d.max_ground_slope);
  map.max_step = r.number(v, "map", "max_step", d.max_step);
  map.fill_radius = r.number(v, "map", "fill_radius", d.fill_radius);
  if (v["ground"].IsDefined()) {
    const std::string g = r.text(v, "map.ground", "ground");
    if (g == "auto")
      map.ground = MapParams::Ground::kAuto;
    else if (g == "scan")
      map.ground = MapParams::Ground::kScan;
    else if (g == "sweep")
      map.ground = MapParams::Ground::kSweep;
    else
      r.fail(v["ground"], "map.ground", "'" + g + "' is not auto, scan or sweep");
  }
  if (const YAML::Node o = v["sensor_origin"]; o.IsDefined()) {
    if (!o.IsSequence() || o.size() != 3) r.fail(o, "map.sensor_origin", "must be [x, y, z]");
    map.sensor_origin = parse_triple(o, r, "map.sensor_origin");
  }
  map.beam_spacing = r.number(v, "map", "beam_spacing", d.beam_spacing);
  map.max_gap = r.number(v, "map", "max_gap", d.max_gap);
  if (v["self_radius"].IsDefined())
    map.self_radius = r.number(v, "map", "self_radius", std::nullopt);
  if (v["max_voxels"].IsDefined()) {
    const double m = r.number(v, "map", "max_voxels", std::nullopt);
    if (m != std::floor(m) || m < 1.0 || m > static_cast<double>(MapParams::kMaxVoxelsCap))
      r.fail(v["max_voxels"], "map.max_voxels",
             "must be a whole number from 1 to " + std::to_string(MapParams::kMaxVoxelsCap) +
                 " (each voxel takes memory in every map stage)");
    map.max_voxels = static_cast<std::uint64_t>(m);
  }
}

void parse_pois(const YAML::Node& root, const Reader& r, Scenario& s) {
  const YAML::Node pois = root["pois"];
  if (!pois.IsDefined()) r.fail(root, "pois", "is required (a list of {id, x, y, z})");
  if (!pois.IsSequence()) r.fail(pois, "pois", "must be a list");
  for (std::size_t i = 0; i < pois.size(); ++i) {
    const std::string key = "pois[" + std::to_string(i) + "]";
    const YAML::Node p = pois[i];
    r.only_keys(p, key, {"id", "x", "y", "z", "normal", "priority"});
    s.pois.push_back(
        {r.text(p, key + ".id", "id"),
         Vec3d(r.number(p, key, "x", std::nullopt), r.number(p, key, "y", std::nullopt),
               r.number(p, key, "z", std::nullopt)),
         std::nullopt});
    if (const YAML::Node nrm = p["normal"]; nrm.IsDefined()) {
      if (!nrm.IsSequence() || nrm.size() != 3)
        r.fail(nrm, key + ".normal", "must be [nx, ny, nz]");
      s.pois.back().normal = parse_triple(nrm, r, key + ".normal");
    }
    if (p["priority"].IsDefined())
      s.pois.back().priority = r.number(p, key, "priority", std::nullopt);
  }
}

void parse_zones(const YAML::Node& zones, const Reader& r, Scenario& s) {
  if (!zones.IsSequence()) r.fail(zones, "zones", "must be a list");
  for (std::size_t i = 0; i < zones.size(); ++i) {
    const std::string key = "zones[" + std::to_string(i) + "]";
    const YAML::Node z = zones[i];
    r.only_keys(z, key, {"name", "utility", "polygon"});
    Zone zone;
    if (z["name"].IsDefined()) zone.name = r.text(z, key + ".name", "name");
    zone.utility = r.number(z, key, "utility", 0.0);
    const YAML::Node poly = z["polygon"];
    if (!poly.IsDefined() || !poly.IsSequence())
      r.fail(z, key + ".polygon", "must be a list of [x, y] corners");
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const YAML::Node c = poly[k];
      const std::string ck = key + ".polygon[" + std::to_string(k) + "]";
      if (!c.IsSequence() || c.size() != 2) r.fail(c, ck, "must be [x, y]");
      YAML::Node m;
      m["x"] = c[0];
      m["y"] = c[1];
      zone.polygon.emplace_back(r.number(m, ck, "x", std::nullopt),
                                r.number(m, ck, "y", std::nullopt));
    }
    s.zones.push_back(std::move(zone));
  }
}

Scenario parse(const YAML::Node& root, const Reader& r, const ScenarioPart& part) {
  const auto& extra_keys = part.extra_keys;
  const auto& extra_format = part.extra_format;
  Scenario s;
  if (!root.IsDefined() || root.IsNull()) r.fail(root, "(file)", "is empty");
  std::set<std::string> keys = {"format", "name",  "epsg",    "start", "vehicle", "sensor",  "map",
                                "pois",   "zones", "observe", "time",  "end",     "vehicles"};
  keys.insert(extra_keys.begin(), extra_keys.end());
  r.only_keys(root, "", keys);
  parse_header(root, r, s, extra_format);
  parse_start(root, r, s);
  if (const YAML::Node v = root["vehicle"]; v.IsDefined()) parse_vehicle(v, r, s.vehicle);
  if (const YAML::Node v = root["sensor"]; v.IsDefined()) parse_sensor(v, r, s.sensor);
  if (const YAML::Node v = root["time"]; v.IsDefined()) parse_time(v, r, s.time);
  if (const YAML::Node v = root["vehicles"]; v.IsDefined()) parse_vehicles(v, r, s);
  // A campaign file reads its own `end` (a pose, checked against the start: io/campaign_io).
  const bool own_end = std::find(extra_keys.begin(), extra_keys.end(), "end") != extra_keys.end();
  if (root["end"].IsDefined() && !own_end) parse_end(root, r, s);
  if (const YAML::Node v = root["map"]; v.IsDefined()) parse_map(v, r, s.map);
  const bool pois_elsewhere = part.pois_in_file && root["pois"].IsScalar();
  if (!pois_elsewhere) parse_pois(root, r, s);
  if (const YAML::Node zones = root["zones"]; zones.IsDefined()) parse_zones(zones, r, s);
  if (pois_elsewhere) return s;  // the caller reads the POIs and validates
  if (const Status st = s.validate(); !st.ok()) throw ParseError{r.name() + ": " + st.message()};
  return s;
}

}  // namespace

Result<Scenario> parse_scenario(const std::string& text, const std::string& name) {
  return parse_scenario(text, name, ScenarioPart{});
}

Result<std::vector<Poi>> read_pois(const std::string& path) {
  auto text = read_input_file(path, "POI file");
  if (!text.ok()) return text.status();
  Reader r(path);
  try {
    const YAML::Node root = YAML::Load(*text);
    if (!root.IsDefined() || root.IsNull()) r.fail(root, "(file)", "is empty");
    r.only_keys(root, "", {"format", "pois"});
    if (root["format"].IsDefined() && r.text(root, "format", "format") != "scantour-pois/1")
      r.fail(root["format"], "format", "is not 'scantour-pois/1'");
    Scenario s;
    parse_pois(root, r, s);
    return s.pois;
  } catch (const ParseError& e) {
    return Status::Invalid(e.message);
  } catch (const YAML::Exception& e) {
    return Status::Invalid(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" +
                           e.msg + ")");
  }
}

Result<Scenario> parse_scenario(const std::string& text, const std::string& name,
                                const ScenarioPart& part) {
  Reader r(name);
  try {
    const YAML::Node root = YAML::Load(text);
    return parse(root, r, part);
  } catch (const ParseError& e) {
    return Status::Invalid(e.message);
  } catch (const YAML::Exception& e) {
    return Status::Invalid(name + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" +
                           e.msg + ")");
  }
}

Result<ScenarioSource> read_scenario_source(const std::string& path) {
  auto text = read_input_file(path, "scenario file");
  if (!text.ok()) return text.status();
  ScenarioSource out;
  ScenarioPart part;
  part.pois_in_file = true;
  auto s = parse_scenario(*text, path, part);
  if (!s.ok()) return s.status();
  out.scenario = std::move(s).value();
  try {
    const YAML::Node pois = YAML::Load(*text)["pois"];
    if (pois.IsScalar()) {
      std::filesystem::path p(pois.Scalar());
      if (p.empty()) return Status::Invalid(path + ": pois: names no file");
      if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
      out.pois_file = p.string();
    }
  } catch (const YAML::Exception& e) {  // parse_scenario read it: not reached
    return Status::Invalid(path + ": not valid YAML (" + e.msg + ")");
  }
  return out;
}

Result<Scenario> read_scenario(const std::string& path) {
  auto src = read_scenario_source(path);
  if (!src.ok()) return src.status();
  if (src->pois_file.empty()) return std::move(src->scenario);
  Scenario s = std::move(src->scenario);
  auto layer = read_poi_layer(src->pois_file, s.epsg);
  if (!layer.ok()) return layer.status();
  for (const LayerPoi& p : layer->pois)
    if (!p.has_z)
      return Status::Invalid(layer->path + ": " + p.feature + " (id '" + p.poi.id +
                             "') is a 2-D point: its height comes from the scan, which plan, map "
                             "and path read (or give its z)");
  s.pois = layer->to_pois();
  if (const Status st = s.validate(); !st.ok()) return st.with_context(path);
  return s;
}

namespace {

/// A string as a YAML scalar that reads back as the same string: plain when it holds only
/// letters, digits and `_-./` and starts with a letter, digit or `_`; else double-quoted, with
/// `\\`, `\"` and control characters escaped (bytes of 0x80 and above are kept as they are).
std::string yaml_string(const std::string& v) {
  auto safe = [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.' || c == '/';
  };
  bool plain = !v.empty() && (std::isalnum(static_cast<unsigned char>(v[0])) || v[0] == '_');
  for (char c : v) plain = plain && safe(static_cast<unsigned char>(c));
  if (plain) return v;
  std::string q = "\"";
  for (char ch : v) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\\' || c == '"') {
      q += '\\';
      q += ch;
    } else if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789ABCDEF";
      q += "\\x";
      q += hex[c >> 4];
      q += hex[c & 15];
    } else {
      q += ch;
    }
  }
  return q + "\"";
}

}  // namespace

std::string format_platform(const Scenario& s) {
  std::ostringstream o;
  const auto d = [](double v) { return format_double(v); };
  o << "vehicle: {length: " << d(s.vehicle.length) << ", width: " << d(s.vehicle.width)
    << ", height: " << d(s.vehicle.height)
    << ", min_turning_radius: " << d(s.vehicle.min_turning_radius)
    << ", can_reverse: " << (s.vehicle.can_reverse ? "true" : "false");
  if (s.vehicle.speed != VehicleParams{}.speed) o << ", speed: " << d(s.vehicle.speed);
  if (s.vehicle.max_reverse) o << ", max_reverse: " << d(*s.vehicle.max_reverse);
  if (s.vehicle.reverse_cost != VehicleParams{}.reverse_cost)
    o << ", reverse_cost: " << d(s.vehicle.reverse_cost);
  o << "}\n";
  o << "sensor: {height: " << d(s.sensor.height) << ", max_range: " << d(s.sensor.max_range);
  if (s.sensor.min_elevation) o << ", min_elevation: " << d(*s.sensor.min_elevation);
  if (s.sensor.max_elevation) o << ", max_elevation: " << d(*s.sensor.max_elevation);
  const SensorParams ds;
  if (s.sensor.sample_spacing != ds.sample_spacing)
    o << ", sample_spacing: " << d(s.sensor.sample_spacing);
  if (s.sensor.max_incidence) o << ", max_incidence: " << d(*s.sensor.max_incidence);
  if (s.sensor.max_point_spacing) o << ", max_point_spacing: " << d(*s.sensor.max_point_spacing);
  if (s.sensor.angular_resolution != ds.angular_resolution)
    o << ", angular_resolution: " << d(s.sensor.angular_resolution);
  if (s.sensor.line_rate != ds.line_rate) o << ", line_rate: " << d(s.sensor.line_rate);
  if (s.sensor.surface_tolerance) o << ", surface_tolerance: " << d(*s.sensor.surface_tolerance);
  o << "}\n";
  o << "map: {resolution: " << d(s.map.resolution)
    << ", max_ground_slope: " << d(s.map.max_ground_slope) << ", max_step: " << d(s.map.max_step);
  if (s.map.fill_radius != MapParams{}.fill_radius) o << ", fill_radius: " << d(s.map.fill_radius);
  if (s.map.ground != MapParams::Ground::kAuto) o << ", ground: " << to_string(s.map.ground);
  if (s.map.sensor_origin)
    o << ", sensor_origin: [" << d(s.map.sensor_origin->x()) << ", " << d(s.map.sensor_origin->y())
      << ", " << d(s.map.sensor_origin->z()) << "]";
  if (s.map.beam_spacing != MapParams{}.beam_spacing)
    o << ", beam_spacing: " << d(s.map.beam_spacing);
  if (s.map.max_gap != MapParams{}.max_gap) o << ", max_gap: " << d(s.map.max_gap);
  if (s.map.self_radius) o << ", self_radius: " << d(*s.map.self_radius);
  if (s.map.max_voxels) o << ", max_voxels: " << *s.map.max_voxels;
  o << "}\n";
  return o.str();
}

std::string format_pois(const std::vector<Poi>& pois) {
  std::ostringstream o;
  const auto d = [](double v) { return format_double(v); };
  o << "pois:\n";
  for (const Poi& p : pois) {
    o << "  - {id: " << yaml_string(p.id) << ", x: " << d(p.position.x())
      << ", y: " << d(p.position.y()) << ", z: " << d(p.position.z());
    if (p.normal)
      o << ", normal: [" << d(p.normal->x()) << ", " << d(p.normal->y()) << ", " << d(p.normal->z())
        << "]";
    if (p.priority) o << ", priority: " << d(*p.priority);
    o << "}\n";
  }
  return o.str();
}

namespace {
/// `vehicles:` (nothing without a fleet); each vehicle is the scenario's `vehicle:` for now.
std::string format_fleet(const Scenario& s) {
  if (s.vehicles.empty()) return "";
  std::ostringstream o;
  const auto d = [](double v) { return format_double(v); };
  const auto pose = [&](const Pose2& p) {
    return "{x: " + d(p.x) + ", y: " + d(p.y) + ", yaw: " + d(p.yaw) + "}";
  };
  o << "vehicles:\n";
  for (const FleetVehicle& v : s.vehicles) {
    o << "  - {id: " << yaml_string(v.id) << ", depot: " << pose(v.depot);
    if (v.end) o << ", end: " << pose(*v.end);
    o << ", max_shift_seconds: " << d(v.max_shift_seconds) << ", shifts: " << v.shifts << "}\n";
  }
  return o.str();
}
}  // namespace

std::string format_scenario(const Scenario& s, const std::string& comment) {
  std::ostringstream o;
  const auto d = [](double v) { return format_double(v); };
  if (!comment.empty()) o << "# " << comment << "\n";
  o << "format: scantour-scenario/1\n";
  if (!s.name.empty()) o << "name: " << yaml_string(s.name) << "\n";
  if (s.epsg) o << "epsg: " << *s.epsg << "\n";
  if (s.observe != ObserveMode::kStops) o << "observe: " << to_string(s.observe) << "\n";
  o << "start: {x: " << d(s.start.x) << ", y: " << d(s.start.y) << ", yaw: " << d(s.start.yaw)
    << "}\n";
  if (s.end != TourEnd::kStart) o << "end: " << to_string(s.end) << "\n";
  o << format_platform(s);
  const TimeParams& t = s.time;
  if (t.survey_speed || t.transit_speed || t.stop_seconds != 0.0 || t.gear_change_seconds != 0.0 ||
      t.shift_overhead_seconds != 0.0) {
    o << "time: {stop_seconds: " << d(t.stop_seconds)
      << ", gear_change_seconds: " << d(t.gear_change_seconds)
      << ", shift_overhead_seconds: " << d(t.shift_overhead_seconds);
    if (t.survey_speed) o << ", survey_speed: " << d(*t.survey_speed);
    if (t.transit_speed) o << ", transit_speed: " << d(*t.transit_speed);
    o << "}\n";
  }
  o << format_fleet(s);
  o << format_pois(s.pois);
  if (!s.zones.empty()) {
    o << "zones:\n";
    for (const Zone& z : s.zones) {
      o << "  - {name: " << yaml_string(z.name.empty() ? "zone" : z.name)
        << ", utility: " << d(z.utility) << ", polygon: [";
      for (std::size_t k = 0; k < z.polygon.size(); ++k)
        o << (k ? ", " : "") << "[" << d(z.polygon[k].x()) << ", " << d(z.polygon[k].y()) << "]";
      o << "]}\n";
    }
  }
  return o.str();
}

}  // namespace scantour::io
