// The viewpoints the vehicle cannot drive into (planner/map_job.hpp, drop_shut_in): the map's
// "reachable" made the drive planner's (issue 28, item 1).

#include <algorithm>
#include <cmath>
#include <limits>

#include "scantour/core/parallel.hpp"
#include "scantour/core/text.hpp"
#include "scantour/planner/map_job.hpp"

namespace scantour::planner {
namespace {

/// The message of a POI that only shut-in viewpoints see; `at` the nearest of them (scan frame).
std::string shut_in_message(const Vec3d& at) {
  return "it is visible only from places the vehicle cannot drive into (the way in is too "
         "tight for its turning radius and footprint); the nearest is (" +
         fixed_text(at.x()) + ", " + fixed_text(at.y()) + ")";
}

/// Adds to the pockets' cells those of the start's component that every way from the start
/// (8-connected over the component's cells) enters through a pocket cell: the vehicle's
/// reference point cannot get there without crossing one (the check's searches move it along
/// the notch's middle, the cells beside it are as shut in).
void close_pockets(const MapJob& job, std::vector<std::uint32_t>& cells) {
  if (cells.empty() || !job.grid) return;
  const density::NavigabilityGrid& grid = *job.grid;
  const GridGeometry& g = grid.geometry();
  const auto s =
      g.cell_of(job.scenario.start.x - job.origin.x(), job.scenario.start.y - job.origin.y());
  if (!s) return;
  const int comp = grid.component(s->first, s->second);
  if (comp < 0) return;
  std::vector<char> mark(g.size(), 0);  // 1 pocket, 2 reached from the start
  for (std::uint32_t c : cells) mark[c] = 1;
  if (mark[g.index(s->first, s->second)]) return;
  std::vector<std::pair<int, int>> todo{*s};
  mark[g.index(s->first, s->second)] = 2;
  while (!todo.empty()) {
    const auto [i, j] = todo.back();
    todo.pop_back();
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int ni = i + di, nj = j + dj;
        if (!g.contains(ni, nj) || grid.component(ni, nj) != comp) continue;
        char& m = mark[g.index(ni, nj)];
        if (m) continue;
        m = 2;
        todo.emplace_back(ni, nj);
      }
  }
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i)
      if (grid.component(i, j) == comp && !mark[g.index(i, j)])
        cells.push_back(static_cast<std::uint32_t>(g.index(i, j)));
  std::sort(cells.begin(), cells.end());
}

}  // namespace

std::vector<char> shut_in_flags(const MapJob& job, const std::vector<visibility::Viewpoint>& vps,
                                const motion::HybridAStarOptions& options, int threads,
                                const StopCondition& stop,
                                std::vector<std::uint32_t>* pocket_cells) {
  std::vector<char> shut(vps.size(), 0);
  if (pocket_cells) pocket_cells->clear();
  if (!job.grid || !job.has_scenario || !job.scenario.vehicle.can_reverse || vps.empty())
    return shut;
  const motion::HybridAStar astar(*job.grid, job.scenario.vehicle, options);
  const Pose2 start{job.scenario.start.x - job.origin.x(), job.scenario.start.y - job.origin.y(),
                    job.scenario.start.yaw};
  // Viewpoints lie close together (one every few metres along a street): a check that meets a
  // state an earlier one got out from stops there. Checks run in fixed chunks, each reading
  // what the chunks before it found, so that the flags do not depend on the thread count.
  // Each shut-in check's cells apart, merged after: the pockets' cells.
  motion::EscapeMemo memo(job.grid->geometry().size(), options.heading_bins);
  std::vector<std::vector<std::int64_t>> reached(kShutInChunk);
  std::vector<std::vector<std::uint32_t>> covered(pocket_cells ? vps.size() : 0);
  for (std::size_t begin = 0; begin < vps.size(); begin += kShutInChunk) {
    const std::size_t count = std::min(kShutInChunk, vps.size() - begin);
    parallel_for(count, threads, [&](std::size_t i) {
      const std::size_t k = begin + i;
      reached[i].clear();
      shut[k] = astar.shut_in(vps[k].sensor.head<2>(), start, kShutInExpansions, stop,
                              pocket_cells ? &covered[k] : nullptr, &memo, &reached[i])
                    ? 1
                    : 0;
    });
    for (std::size_t i = 0; i < count; ++i) memo.add(reached[i]);
  }
  if (pocket_cells) {
    for (const auto& c : covered) pocket_cells->insert(pocket_cells->end(), c.begin(), c.end());
    std::sort(pocket_cells->begin(), pocket_cells->end());
    pocket_cells->erase(std::unique(pocket_cells->begin(), pocket_cells->end()),
                        pocket_cells->end());
  }
  return shut;
}

std::size_t drop_shut_in(MapJob& job, const motion::HybridAStarOptions& options, int threads,
                         const StopCondition& stop) {
  if (!job.viewpoints) return 0;
  auto& vs = *job.viewpoints;
  const std::vector<char> shut =
      shut_in_flags(job, vs.viewpoints, options, threads, stop, &vs.pocket_cells);
  close_pockets(job, vs.pocket_cells);
  const std::size_t n = shut.size();
  const auto dropped = static_cast<std::size_t>(std::count(shut.begin(), shut.end(), 1));
  if (dropped == 0) return 0;

  // The POIs seen before and after; for those only shut-in viewpoints saw, the nearest of them.
  const std::size_t m = vs.matrix.num_pois();
  std::vector<char> seen_after(m, 0);
  std::vector<double> nearest(m, std::numeric_limits<double>::infinity());
  std::vector<Vec3d> nearest_at(m, Vec3d::Zero());
  std::vector<visibility::Viewpoint> kept;
  kept.reserve(n - dropped);
  for (std::size_t k = 0; k < n; ++k) {
    auto& v = vs.viewpoints[k];
    for (PoiId q : v.sees) {
      if (!shut[k]) {
        seen_after[q.index()] = 1;
        continue;
      }
      const double d = (v.sensor - job.scenario.pois[q.index()].position + job.origin).norm();
      if (d < nearest[q.index()]) {
        nearest[q.index()] = d;
        nearest_at[q.index()] = v.sensor;
      }
    }
    if (!shut[k]) kept.push_back(std::move(v));
  }
  vs.viewpoints = std::move(kept);
  std::vector<std::vector<PoiId>> rows;
  rows.reserve(vs.viewpoints.size());
  for (const auto& v : vs.viewpoints) rows.push_back(v.sees);
  vs.matrix = VisibilityMatrix(m, std::move(rows));
  for (std::size_t q = 0; q < m; ++q)
    if (!seen_after[q] && std::isfinite(nearest[q]))
      vs.unobserved.push_back({PoiId(q), visibility::Unobservable::kNotReachable,
                               shut_in_message(nearest_at[q] + job.origin), nearest_at[q],
                               std::nullopt, std::nullopt});
  std::sort(vs.unobserved.begin(), vs.unobserved.end(),
            [](const auto& a, const auto& b) { return a.poi < b.poi; });
  return dropped;
}

}  // namespace scantour::planner
