// Stored stage artefacts (planner/artefacts.hpp): folders, manifests and the binary layouts of
// the viewpoints, pass-by candidates and arc tables. The stage keys are in stage_keys.cpp.

#include "scantour/planner/artefacts.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "scantour/core/bytes.hpp"
#include "scantour/core/input_file.hpp"
#include "scantour/core/text.hpp"
#include "scantour/core/version.hpp"
#include "scantour/io/files.hpp"

namespace scantour::planner {
namespace {

constexpr const char* kFormat = "scantour-artefact/1";
// The visibility stage's set (/2: with the pockets' cells) and the pass-by candidates (/1).
constexpr std::string_view kViewpointsMagic = "scantour-viewpoints/2\n";
constexpr std::string_view kPassByMagic = "scantour-viewpoints/1\n";
constexpr std::string_view kArcsMagic = "scantour-arcs/1\n";

std::string hash_of(std::string_view bytes) {
  return Hasher().bytes(bytes).hex();
}

std::string manifest_path(const std::string& dir, const std::string& stage) {
  return dir + "/" + stage + "/manifest.json";
}

/// A stage's folder: its files and a manifest naming the key, the files' sizes and hashes, and
/// `extra` (stage-specific fields).
Status write_stage(const std::string& dir, const std::string& stage, const std::string& key,
                   std::vector<std::pair<std::string, std::string>> files,
                   nlohmann::json extra = nlohmann::json::object()) {
  // A stage folder is replaced only when it is one: a folder of the user's of the same name
  // stays as it is.
  std::error_code ec;
  const std::string folder = dir + "/" + stage;
  if (std::filesystem::exists(folder, ec) && !std::filesystem::is_empty(folder, ec) &&
      !std::filesystem::exists(manifest_path(dir, stage), ec))
    return Status::Invalid(folder +
                           ": holds files that are not a stored stage's (no "
                           "manifest.json); store the stages in another folder");
  io::OutputSet out(folder, io::Overwrite::kYes);
  nlohmann::json listed = nlohmann::json::object();
  for (auto& [name, bytes] : files) {
    listed[name] = {{"bytes", bytes.size()}, {"fnv1a64", hash_of(bytes)}};
    out.add(name, std::move(bytes));
  }
  nlohmann::json m = {{"format", kFormat},
                      {"stage", stage},
                      {"key", key},
                      {"scantour", kVersion},
                      {"files", listed}};
  for (auto it = extra.begin(); it != extra.end(); ++it) m[it.key()] = it.value();
  out.add("manifest.json", json_text(m, 1) + "\n");
  return out.commit().with_context("stage artefacts");
}

Result<nlohmann::json> read_manifest(const std::string& dir, const std::string& stage) {
  const std::string path = manifest_path(dir, stage);
  auto text = read_input_file(path, "stage manifest");
  if (!text.ok()) return text.status();
  try {
    auto j = nlohmann::json::parse(*text);
    if (!j.is_object() || j.value("format", "") != kFormat || j.value("stage", "") != stage ||
        !j.contains("key") || !j["key"].is_string() || !j.contains("files") ||
        !j["files"].is_object())
      return Status::Invalid(path + ": not a " + std::string(kFormat) + " manifest of the " +
                             stage + " stage");
    return j;
  } catch (const nlohmann::json::exception& e) {
    return Status::Invalid(path + ": not JSON (" + e.what() + ")");
  }
}

// ---- viewpoints

void put_vec3(ByteWriter& w, const Vec3d& v) {
  for (int a = 0; a < 3; ++a) w.put<double>(v[a]);
}
Vec3d get_vec3(ByteReader& r, const char* field) {
  Vec3d v;
  for (int a = 0; a < 3; ++a) v[a] = r.get<double>(field);
  return v;
}
void put_optional(ByteWriter& w, const std::optional<Vec3d>& v) {
  w.put_bool(v.has_value());
  if (v) put_vec3(w, *v);
}
std::optional<Vec3d> get_optional(ByteReader& r, const char* field) {
  if (!r.get_bool(field)) return std::nullopt;
  return get_vec3(r, field);
}

void put_viewpoint(ByteWriter& w, const visibility::Viewpoint& v) {
  w.put<std::uint8_t>(static_cast<std::uint8_t>(v.kind));
  w.put<std::int32_t>(v.cell_i);
  w.put<std::int32_t>(v.cell_j);
  put_vec3(w, v.sensor);
  w.put<float>(v.clearance);
  std::vector<std::int32_t> sees;
  for (PoiId q : v.sees) sees.push_back(q.value);
  w.put_vector(sees);
  w.put<std::int32_t>(v.for_poi.value);
  w.put<std::int32_t>(v.cluster);
}

/// A viewpoint; its POIs must be below `num_pois` (0: not checked).
visibility::Viewpoint get_viewpoint(ByteReader& r, std::size_t num_pois) {
  visibility::Viewpoint v;
  const auto kind = r.get<std::uint8_t>("viewpoint kind");
  if (kind > 2) r.fail("viewpoint kind", "unknown kind " + std::to_string(kind));
  v.kind = static_cast<visibility::ViewpointKind>(kind);
  v.cell_i = r.get<std::int32_t>("viewpoint cell");
  v.cell_j = r.get<std::int32_t>("viewpoint cell");
  v.sensor = get_vec3(r, "viewpoint sensor");
  v.clearance = r.get<float>("viewpoint clearance");
  for (std::int32_t q : r.get_vector<std::int32_t>("viewpoint POIs")) {
    if (q < 0 || (num_pois && static_cast<std::size_t>(q) >= num_pois))
      r.fail("viewpoint POIs",
             "POI " + std::to_string(q) + " is not one of the " + std::to_string(num_pois));
    v.sees.push_back(PoiId(q));
  }
  v.for_poi = PoiId(r.get<std::int32_t>("viewpoint POI"));
  v.cluster = r.get<std::int32_t>("viewpoint cluster");
  return v;
}

std::string encode_viewpoints(const visibility::ViewpointSet& s) {
  ByteWriter w;
  for (char c : kViewpointsMagic) w.put<char>(c);
  w.put<std::uint64_t>(s.viewpoints.size());
  for (const auto& v : s.viewpoints) put_viewpoint(w, v);
  w.put<std::uint64_t>(s.unobserved.size());
  for (const auto& u : s.unobserved) {
    w.put<std::int32_t>(u.poi.value);
    w.put<std::uint8_t>(static_cast<std::uint8_t>(u.reason));
    w.put_string(u.message);
    put_optional(w, u.nearest_position);
    put_optional(w, u.blocked_at);
    put_optional(w, u.nudge_to);
  }
  put_geometry(w, s.seen_count.geometry());
  w.put_vector(s.seen_count.data());
  w.put<std::int32_t>(s.num_clusters);
  w.put<std::uint64_t>(s.rays_cast);
  w.put<double>(0.0);  // ray_seconds: not stored, so the file is the same each run
  w.put_vector(s.pocket_cells);
  return w.take();
}

Result<visibility::ViewpointSet> decode_viewpoints(std::string_view bytes, const std::string& what,
                                                   std::size_t num_pois) {
  ByteReader r(bytes, what);
  r.expect_magic(kViewpointsMagic);
  visibility::ViewpointSet s;
  const std::size_t n = r.get_count("viewpoints", 49);
  std::vector<std::vector<PoiId>> rows;
  for (std::size_t k = 0; k < n && r.status().ok(); ++k) {
    s.viewpoints.push_back(get_viewpoint(r, num_pois));
    rows.push_back(s.viewpoints.back().sees);
  }
  const std::size_t nu = r.get_count("unobserved POIs", 16);
  for (std::size_t k = 0; k < nu && r.status().ok(); ++k) {
    visibility::UnobservedPoi u;
    u.poi = PoiId(r.get<std::int32_t>("unobserved POI"));
    if (u.poi.value < 0 || static_cast<std::size_t>(u.poi.value) >= num_pois)
      r.fail("unobserved POI", "POI " + std::to_string(u.poi.value) + " is not one of the " +
                                   std::to_string(num_pois));
    const auto reason = r.get<std::uint8_t>("unobserved reason");
    if (reason > 4) r.fail("unobserved reason", "unknown reason " + std::to_string(reason));
    u.reason = static_cast<visibility::Unobservable>(reason);
    u.message = r.get_string("unobserved message");
    u.nearest_position = get_optional(r, "unobserved position");
    u.blocked_at = get_optional(r, "unobserved position");
    u.nudge_to = get_optional(r, "unobserved position");
    s.unobserved.push_back(std::move(u));
  }
  const GridGeometry g = get_geometry(r, "seen-count geometry");
  auto counts = r.get_vector<std::uint16_t>("seen counts");
  if (r.status().ok() && counts.size() != g.size())
    r.fail("seen counts", "do not fill the grid they are for");
  s.seen_count = Grid2D<std::uint16_t>(r.status().ok() ? g : GridGeometry{}, 0);
  if (r.status().ok()) s.seen_count.data() = std::move(counts);
  s.num_clusters = r.get<std::int32_t>("clusters");
  s.rays_cast = static_cast<std::size_t>(r.get<std::uint64_t>("rays"));
  s.ray_seconds = r.get<double>("ray seconds");
  s.pocket_cells = r.get_vector<std::uint32_t>("pocket cells");
  if (r.status().ok() && g.size() > 0)
    for (std::uint32_t c : s.pocket_cells)
      if (c >= g.size()) {
        r.fail("pocket cells", "a cell lies outside the grid");
        break;
      }
  if (auto st = r.finish(); !st.ok()) return st;
  s.matrix = VisibilityMatrix(num_pois, std::move(rows));
  return s;
}

// ---- arcs

void put_arc(ByteWriter& w, const ArcResult& a) {
  w.put<std::uint8_t>(static_cast<std::uint8_t>(a.status));
  w.put_string(a.message);
  w.put<std::uint64_t>(a.path.size());
  for (const PathPose& p : a.path) {
    w.put<double>(p.x);
    w.put<double>(p.y);
    w.put<double>(p.yaw);
    w.put_bool(p.reverse);
  }
  w.put<double>(a.length);
  w.put<double>(a.cost);
  w.put<double>(a.arrival.x);
  w.put<double>(a.arrival.y);
  w.put<double>(a.arrival.yaw);
  w.put<std::uint64_t>(a.expansions);
  w.put<double>(0.0);  // the arc's planning time: not stored, so the file is the same each run
  w.put<std::int32_t>(a.gear_changes);
}

ArcResult get_arc(ByteReader& r) {
  ArcResult a;
  const auto status = r.get<std::uint8_t>("arc status");
  if (status > 4) r.fail("arc status", "unknown status " + std::to_string(status));
  a.status = static_cast<ArcStatus>(status);
  a.message = r.get_string("arc message");
  const std::size_t n = r.get_count("arc poses", 25);
  a.path.reserve(n);
  for (std::size_t k = 0; k < n && r.status().ok(); ++k) {
    PathPose p;
    p.x = r.get<double>("arc pose");
    p.y = r.get<double>("arc pose");
    p.yaw = r.get<double>("arc pose");
    p.reverse = r.get_bool("arc pose");
    a.path.push_back(p);
  }
  a.length = r.get<double>("arc length");
  a.cost = r.get<double>("arc cost");
  a.arrival.x = r.get<double>("arc arrival");
  a.arrival.y = r.get<double>("arc arrival");
  a.arrival.yaw = r.get<double>("arc arrival");
  a.expansions = static_cast<std::size_t>(r.get<std::uint64_t>("arc expansions"));
  a.seconds = r.get<double>("arc seconds");
  a.gear_changes = r.get<std::int32_t>("arc gear changes");
  return a;
}

}  // namespace

ArtefactStore::ArtefactStore(std::string dir, Access access)
    : dir_(std::move(dir)), access_(access) {}

std::optional<std::string> ArtefactStore::stored_key(const std::string& stage) const {
  std::error_code ec;
  if (!std::filesystem::exists(manifest_path(dir_, stage), ec)) return std::nullopt;
  auto m = read_manifest(dir_, stage);
  if (!m.ok()) return std::nullopt;
  return (*m)["key"].get<std::string>();
}

Result<std::string> ArtefactStore::read_checked(const std::string& stage, const std::string& key,
                                                const std::string& file) const {
  auto m = read_manifest(dir_, stage);
  if (!m.ok()) return m.status();
  const std::string path = dir_ + "/" + stage + "/" + file;
  if ((*m)["key"] != key)
    return Status::Invalid(manifest_path(dir_, stage) + ": made from other inputs (key " +
                           (*m)["key"].get<std::string>() + ", these give " + key + ")");
  const auto& f = (*m)["files"];
  if (!f.contains(file) || !f[file].is_object())
    return Status::Invalid(manifest_path(dir_, stage) + ": does not list " + file);
  auto bytes = read_input_file(path, "stage artefact");
  if (!bytes.ok()) return bytes.status();
  if (f[file].value("bytes", std::uint64_t{0}) != bytes->size() ||
      f[file].value("fnv1a64", "") != hash_of(*bytes))
    return Status::Invalid(path +
                           ": its size or hash differs from its manifest's (a damaged "
                           "or changed file)");
  return bytes;
}

Result<MapJob> ArtefactStore::read_map(const std::string& key, const Scenario& scenario) const {
  auto grid_bytes = read_checked("map", key, "navigability.grid");
  if (!grid_bytes.ok()) return grid_bytes.status();
  if (auto bt = read_checked("map", key, "occupancy.bt"); !bt.ok()) return bt.status();
  auto m = read_manifest(dir_, "map");
  if (!m.ok()) return m.status();
  const auto& o = (*m)["local_origin"];
  if (!o.is_array() || o.size() != 3 || !o[0].is_number() || !o[1].is_number() ||
      !o[2].is_number() || !(*m)["source"].is_string())
    return Status::Invalid(manifest_path(dir_, "map") + ": no local_origin or source");
  MapJob job;
  job.source = (*m)["source"].get<std::string>();
  job.origin = Vec3d(o[0].get<double>(), o[1].get<double>(), o[2].get<double>());
  job.scenario = scenario;
  job.has_scenario = true;
  auto map = density::OccupancyMap::read_bt(dir_ + "/map/occupancy.bt",
                                            {std::numeric_limits<std::uint64_t>::max()});
  if (!map.ok()) return map.status();
  job.map.emplace(std::move(map).value());
  auto grid = density::NavigabilityGrid::deserialize(*grid_bytes, dir_ + "/map/navigability.grid");
  if (!grid.ok()) return grid.status();
  job.grid.emplace(std::move(grid).value());
  return job;
}

Status ArtefactStore::write_map(const std::string& key, const MapJob& job,
                                const std::string& scan_key) const {
  if (!writable()) return Status::Ok();
  const Vec3d& o = job.origin;
  return write_stage(
      dir_, "map", key,
      {{"occupancy.bt", job.map->to_bt()}, {"navigability.grid", job.grid->serialize()}},
      {{"source", job.source}, {"scan_key", scan_key}, {"local_origin", {o.x(), o.y(), o.z()}}});
}

Result<MapInput> ArtefactStore::map_input() const {
  auto m = read_manifest(dir_, "map");
  if (!m.ok()) return m.status();
  if (!(*m)["source"].is_string() || !(*m)["scan_key"].is_string())
    return Status::Invalid(manifest_path(dir_, "map") + ": no source or scan_key");
  return MapInput{(*m)["scan_key"].get<std::string>(), (*m)["source"].get<std::string>()};
}

Result<visibility::ViewpointSet> ArtefactStore::read_visibility(const std::string& key,
                                                                std::size_t num_pois) const {
  auto bytes = read_checked("visibility", key, "viewpoints.bin");
  if (!bytes.ok()) return bytes.status();
  return decode_viewpoints(*bytes, dir_ + "/visibility/viewpoints.bin", num_pois);
}

Status ArtefactStore::write_visibility(const std::string& key,
                                       const visibility::ViewpointSet& set) const {
  if (!writable()) return Status::Ok();
  return write_stage(dir_, "visibility", key, {{"viewpoints.bin", encode_viewpoints(set)}},
                     {{"viewpoints", set.viewpoints.size()}, {"pois", set.matrix.num_pois()}});
}

Result<std::vector<visibility::Viewpoint>> ArtefactStore::read_pass_by(
    const std::string& key) const {
  auto bytes = read_checked("pass_by", key, "pass_by.bin");
  if (!bytes.ok()) return bytes.status();
  ByteReader r(*bytes, dir_ + "/pass_by/pass_by.bin");
  r.expect_magic(kPassByMagic);
  std::vector<visibility::Viewpoint> out;
  const std::size_t n = r.get_count("pass-by candidates", 49);
  for (std::size_t k = 0; k < n && r.status().ok(); ++k) out.push_back(get_viewpoint(r, 0));
  if (auto s = r.finish(); !s.ok()) return s;
  return out;
}

Status ArtefactStore::write_pass_by(const std::string& key,
                                    const std::vector<visibility::Viewpoint>& candidates) const {
  if (!writable()) return Status::Ok();
  ByteWriter w;
  for (char c : kPassByMagic) w.put<char>(c);
  w.put<std::uint64_t>(candidates.size());
  for (const auto& v : candidates) put_viewpoint(w, v);
  return write_stage(dir_, "pass_by", key, {{"pass_by.bin", w.take()}},
                     {{"candidates", candidates.size()}});
}

Result<std::vector<tour::ArcCache::KeyedArc>> ArtefactStore::read_arcs(
    const std::string& key, std::size_t nodes, std::vector<BoundPair>* bounds) const {
  auto bytes = read_checked("arcs", key, "arcs.bin");
  if (!bytes.ok()) return bytes.status();
  ByteReader r(*bytes, dir_ + "/arcs/arcs.bin");
  r.expect_magic(kArcsMagic);
  std::vector<tour::ArcCache::KeyedArc> out;
  const auto stored_nodes = r.get<std::uint64_t>("nodes");
  if (r.status().ok() && nodes && stored_nodes != nodes)
    r.fail("nodes", "the table is of " + std::to_string(stored_nodes) + " nodes, the problem has " +
                        std::to_string(nodes));
  const std::size_t n = r.get_count("arcs", 90);
  for (std::size_t k = 0; k < n && r.status().ok(); ++k) {
    const auto arc_key = r.get<std::uint64_t>("arc key");
    r.get<double>("arc lower bound");
    out.emplace_back(arc_key, std::make_shared<const ArcResult>(get_arc(r)));
  }
  const std::size_t nb = r.get_count("bound pairs", 16);
  for (std::size_t k = 0; k < nb && r.status().ok(); ++k) {
    BoundPair b;
    b.from = r.get<std::int32_t>("bound pair");
    b.to = r.get<std::int32_t>("bound pair");
    b.lower_bound = r.get<double>("bound pair");
    if (bounds) bounds->push_back(b);
  }
  if (auto s = r.finish(); !s.ok()) return s;
  return out;
}

Status ArtefactStore::write_arcs(const std::string& key, const tour::ArcCache& cache,
                                 const std::vector<BoundPair>& bounds) const {
  if (!writable()) return Status::Ok();
  const auto arcs = cache.planned_arcs();
  ByteWriter w;
  for (char c : kArcsMagic) w.put<char>(c);
  w.put<std::uint64_t>(cache.nodes().size());
  w.put<std::uint64_t>(arcs.size());
  std::size_t found = 0;
  for (const auto& [arc_key, arc] : arcs) {
    w.put<std::uint64_t>(arc_key);
    // The pair's lower bound where its row is known (NaN else, and for arcs from a pose).
    double lb = std::numeric_limits<double>::quiet_NaN();
    if (!(arc_key >> 63)) {
      int from = 0, bin = 0, to = 0;
      tour::ArcCache::key_parts(arc_key, from, bin, to);
      if (auto b = cache.known_lower_bound(NodeIndex(from), NodeIndex(to))) lb = *b;
    }
    w.put<double>(lb);
    put_arc(w, *arc);
    found += arc->found() ? 1 : 0;
  }
  w.put<std::uint64_t>(bounds.size());
  for (const BoundPair& b : bounds) {
    w.put<std::int32_t>(b.from);
    w.put<std::int32_t>(b.to);
    w.put<double>(b.lower_bound);
  }
  return write_stage(dir_, "arcs", key, {{"arcs.bin", w.take()}},
                     {{"nodes", cache.nodes().size()},
                      {"arcs", arcs.size()},
                      {"found", found},
                      {"bound_pairs", bounds.size()}});
}

Result<std::string> file_hash(const std::string& path) {
  auto bytes = read_input_file(path, "scan");
  if (!bytes.ok()) return bytes.status();
  return hash_of(*bytes);
}

}  // namespace scantour::planner
