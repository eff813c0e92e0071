// Colocated and near-duplicate POIs merged into one (planner/poi_merge.hpp).

#include "scantour/planner/poi_merge.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <unordered_map>

namespace scantour::planner {
namespace {

using Cell = std::array<std::int64_t, 3>;

struct CellHash {
  std::size_t operator()(const Cell& c) const noexcept {
    std::uint64_t h = 1469598103934665603ull;
    for (std::int64_t v : c) h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ull;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

/// The cell of `p` on a lattice of edge `tol`; none when a coordinate is beyond what an int64
/// holds (such a POI merges with nothing: the scan's extent refuses it later).
std::optional<Cell> cell_of(const Vec3d& p, double tol) {
  Cell c{};
  for (int a = 0; a < 3; ++a) {
    const double q = std::floor(p[a] / tol);
    if (!std::isfinite(q) || std::abs(q) > 4e18) return std::nullopt;
    c[a] = static_cast<std::int64_t>(q);
  }
  return c;
}

/// Whether two POIs' normals are one: both unset, or both set and within kPoiMergeNormalAngle.
bool same_normal(const std::optional<Vec3d>& a, const std::optional<Vec3d>& b) {
  if (!a || !b) return !a && !b;
  const auto ua = unit_vector(*a), ub = unit_vector(*b);
  if (!ua || !ub) return false;
  return ua->dot(*ub) >= std::cos(kPoiMergeNormalAngle);
}

}  // namespace

PoiMerge merge_pois(const Scenario& scenario, double resolution) {
  PoiMerge m;
  m.original_pois = scenario.pois.size();
  m.tolerance = kPoiMergeFraction * resolution;
  m.merged = scenario;
  m.merged.pois.clear();
  const double tol = m.tolerance;
  std::unordered_map<Cell, std::vector<std::size_t>, CellHash> reps;  // cell -> merged POIs
  reps.reserve(scenario.pois.size());
  for (std::size_t i = 0; i < scenario.pois.size(); ++i) {
    const Poi& p = scenario.pois[i];
    const auto c = tol > 0.0 ? cell_of(p.position, tol) : std::nullopt;
    std::optional<std::size_t> joined;
    // A representative within `tol` lies in one of the 27 cells around p's.
    for (int dx = -1; dx <= 1 && c && !joined; ++dx)
      for (int dy = -1; dy <= 1 && !joined; ++dy)
        for (int dz = -1; dz <= 1 && !joined; ++dz) {
          const auto it = reps.find({(*c)[0] + dx, (*c)[1] + dy, (*c)[2] + dz});
          if (it == reps.end()) continue;
          for (std::size_t r : it->second) {
            const Poi& q = m.merged.pois[r];
            if ((q.position - p.position).norm() <= tol && same_normal(q.normal, p.normal)) {
              joined = r;
              break;
            }
          }
        }
    if (joined) {
      m.members[*joined].push_back(i);
      continue;
    }
    if (c) reps[*c].push_back(m.merged.pois.size());
    m.merged.pois.push_back(p);
    m.members.push_back({i});
  }
  if (!m.any()) m.merged.pois = scenario.pois;
  return m;
}

namespace {

/// `ids` with each merged POI's members after it.
std::vector<std::string> expanded(
    const std::vector<std::string>& ids,
    const std::unordered_map<std::string, const std::vector<std::string>*>& more) {
  std::vector<std::string> out;
  out.reserve(ids.size());
  for (const auto& id : ids) {
    out.push_back(id);
    if (const auto it = more.find(id); it != more.end())
      out.insert(out.end(), it->second->begin(), it->second->end());
  }
  return out;
}

/// `items` with a copy of each whose id (`id_of`) is a merged POI's, for each of its members.
template <class T, class Id>
void expand_items(std::vector<T>& items,
                  const std::unordered_map<std::string, const std::vector<std::string>*>& more,
                  Id id_of) {
  std::vector<T> out;
  out.reserve(items.size());
  for (auto& x : items) {
    const auto it = more.find(id_of(x));
    out.push_back(x);
    if (it == more.end()) continue;
    for (const auto& id : *it->second) {
      T copy = x;
      id_of(copy) = id;
      out.push_back(std::move(copy));
    }
  }
  items = std::move(out);
}

}  // namespace

void expand_plan(const PoiMerge& merge, const Scenario& original, Plan& plan) {
  plan.pois = original.pois.size();
  if (!merge.any()) return;
  // Per merged POI's id: the ids of the others it stands for.
  std::vector<std::vector<std::string>> others;
  others.reserve(merge.members.size());
  std::unordered_map<std::string, const std::vector<std::string>*> more;
  for (std::size_t k = 0; k < merge.members.size(); ++k) {
    const auto& ms = merge.members[k];
    if (ms.size() < 2) continue;
    std::vector<std::string> group;
    for (std::size_t i : ms) group.push_back(original.pois[i].id);
    plan.merged_pois.push_back(group);
    others.emplace_back(group.begin() + 1, group.end());
  }
  std::size_t g = 0;
  for (const auto& group : plan.merged_pois) more.emplace(group.front(), &others[g++]);
  for (auto& s : plan.stops) {
    s.observes = expanded(s.observes, more);
    s.sees = expanded(s.sees, more);
  }
  expand_items(plan.observations, more, [](auto& x) -> std::string& { return x.poi; });
  expand_items(plan.unobserved, more, [](auto& x) -> std::string& { return x.id; });
}

}  // namespace scantour::planner
