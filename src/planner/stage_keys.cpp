// The keys of the stored stages (planner/artefacts.hpp): each hashes its upstream key and every
// option and scenario field its result depends on. A field left out would let a stale stage be
// read back, so each struct is hashed whole where the stage reads most of it; leaving a field
// in only costs a recomputation when it changes.

#include <algorithm>

#include "scantour/core/bytes.hpp"
#include "scantour/planner/artefacts.hpp"

namespace scantour::planner {
namespace {

void add_vec3(Hasher& h, const Vec3d& v) {
  for (int a = 0; a < 3; ++a) h.add<double>(v[a]);
}
void add_optional(Hasher& h, const std::optional<double>& v) {
  h.add<std::uint8_t>(v ? 1 : 0).add<double>(v.value_or(0.0));
}
void add_optional(Hasher& h, const std::optional<Vec3d>& v) {
  h.add<std::uint8_t>(v ? 1 : 0);
  add_vec3(h, v.value_or(Vec3d::Zero()));
}

void add_vehicle(Hasher& h, const VehicleParams& v) {
  h.add(v.length).add(v.width).add(v.height).add(v.min_turning_radius);
  h.add<std::uint8_t>(v.can_reverse ? 1 : 0).add(v.speed);
  // The reversing limits, hashed only when set apart from their defaults (stores made before
  // they existed keep their keys).
  if (v.max_reverse || v.reverse_cost != VehicleParams{}.reverse_cost) {
    h.text("reverse");
    add_optional(h, v.max_reverse);
    h.add(v.reverse_cost);
  }
}

void add_sensor(Hasher& h, const SensorParams& s) {
  h.add(s.height).add(s.max_range);
  add_optional(h, s.min_elevation);
  add_optional(h, s.max_elevation);
  h.add(s.sample_spacing);
  add_optional(h, s.max_incidence);
  add_optional(h, s.max_point_spacing);
  h.add(s.angular_resolution).add(s.line_rate);
  add_optional(h, s.surface_tolerance);
}

void add_map(Hasher& h, const MapParams& m) {
  h.add(m.resolution).add(m.max_ground_slope).add(m.max_step).add(m.fill_radius);
  h.add<int>(static_cast<int>(m.ground));
  add_optional(h, m.sensor_origin);
  h.add(m.beam_spacing).add(m.max_gap);
  add_optional(h, m.self_radius);
  h.add<std::uint8_t>(m.max_voxels ? 1 : 0).add<std::uint64_t>(m.max_voxels.value_or(0));
}

/// A zone's name is not read by the map: only its utility and polygon.
void add_zones(Hasher& h, const std::vector<Zone>& zones) {
  h.add<std::uint64_t>(zones.size());
  for (const Zone& z : zones) {
    h.add(z.utility).add<std::uint64_t>(z.polygon.size());
    for (const Vec2d& c : z.polygon) h.add(c.x()).add(c.y());
  }
}

void add_pois(Hasher& h, const std::vector<Poi>& pois) {
  h.add<std::uint64_t>(pois.size());
  for (const Poi& p : pois) {
    h.text(p.id);
    add_vec3(h, p.position);
    add_optional(h, p.normal);
  }
}

void add_clean(Hasher& h, const cloud::CleanOptions& c) {
  h.add<std::uint8_t>(c.crop ? 1 : 0);
  if (c.crop) {
    add_vec3(h, c.crop->min);
    add_vec3(h, c.crop->max);
  }
  add_optional(h, c.range_origin);
  h.add(c.min_range).add(c.max_range).add(c.voxel_size);
  add_optional(h, c.origin);
  h.add<std::uint8_t>(c.drop_zero ? 1 : 0).add<std::uint8_t>(c.allow_empty ? 1 : 0);
}

void add_hybrid(Hasher& h, const motion::HybridAStarOptions& o) {
  h.add<int>(o.heading_bins).add<int>(o.analytic_every).add(o.analytic_near);
  h.add(o.heuristic_weight).add<std::uint64_t>(o.heuristic_cache_bytes).add(o.lower_bound_radius);
  h.add(o.step).add(o.steer_factor).add(o.gear_change_cost).add(o.sample_step);
  h.add<std::uint64_t>(o.max_nodes).add<std::uint64_t>(o.pocket_after);
  h.add<std::uint64_t>(o.pocket_expansions).add(o.pocket_turns);
}

/// The stages' format and algorithms' version: a change that makes a stored stage read back
/// differ from the stage computed raises it, so that old stores are computed again (2: the
/// surface tolerance of sight lines, and the sensor's quality limits at stops; 3: viewpoints the
/// vehicle is shut in at, and the hybrid A*'s pocket check).
constexpr int kStageVersion = 4;

}  // namespace

std::string scan_key(const std::string& input_hash, const std::string& source,
                     const cloud::CleanOptions& clean) {
  Hasher h;
  h.text("scan").add<int>(kStageVersion).text(input_hash).text(source);
  add_clean(h, clean);
  return h.hex();
}

StageKeys stage_keys(const Scenario& sc, const PlannerOptions& o, const std::string& scan,
                     bool drive) {
  StageKeys k;
  const MapJobOptions mo = o.map_job_options();
  // The map: the scan and how it is read (scan_key), the resolution, and what the
  // navigability grid reads of the scenario (the map parameters, the vehicle's size, the zones).
  Hasher map;
  map.text("map").text(scan);
  map.add(mo.resolution.value_or(sc.map.resolution));
  add_optional(map, mo.fill_radius);
  add_optional(map, mo.ray_origin);
  map.add<std::uint64_t>(mo.max_grid_cells);
  add_map(map, sc.map);
  map.add(sc.vehicle.length).add(sc.vehicle.width).add(sc.vehicle.height);
  add_zones(map, sc.zones);
  k.map = map.hex();
  // The visibility: the map, the POIs, the sensor, the start (the reachable component).
  Hasher vis;
  vis.text("visibility").text(k.map);
  add_pois(vis, sc.pois);
  add_sensor(vis, sc.sensor);
  if (mo.reachable_from_start) vis.add(sc.start.x).add(sc.start.y);  // a tile reads no start
  vis.add<int>(static_cast<int>(mo.geometry)).add<int>(mo.stride);
  vis.add<std::uint8_t>(mo.reachable_from_start ? 1 : 0).add(mo.cluster_block);
  // The shut-in check (drop_shut_in): the vehicle's turns and the hybrid A*'s lattice.
  vis.add<std::uint8_t>(mo.drop_shut_in ? 1 : 0);
  add_vehicle(vis, sc.vehicle);
  add_hybrid(vis, mo.hybrid_astar);
  vis.add<std::uint64_t>(kShutInExpansions).add<std::uint64_t>(kShutInChunk);
  if (drive) vis.text("drive");  // drive-by viewpoints: seen from ground the car passes
  k.visibility = vis.hex();
  // The pass-by candidates: the visibility, their spacing, the drive-by observer's options
  // (the sensor, the vehicle's speed).
  Hasher pass;
  pass.text("pass_by").text(k.visibility).add(o.pass_by_spacing);
  pass.add(sc.vehicle.speed).add(std::max(2.0, sc.sensor.max_range / 3.0));
  k.pass_by = pass.hex();
  // The arc table: its nodes (the start and the viewpoints: the stage above), the vehicle and
  // the hybrid A*'s options.
  Hasher arcs;
  arcs.text("arcs").text(drive && o.pass_by ? k.pass_by : k.visibility);
  add_vehicle(arcs, sc.vehicle);
  add_hybrid(arcs, o.hybrid_astar);
  arcs.add<std::uint64_t>(o.arc_expansions);
  k.arcs = arcs.hex();
  return k;
}

}  // namespace scantour::planner
