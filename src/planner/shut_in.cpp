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

}  // namespace

std::vector<char> shut_in_flags(const MapJob& job, const std::vector<visibility::Viewpoint>& vps,
                                const motion::HybridAStarOptions& options, int threads,
                                const StopCondition& stop) {
  std::vector<char> shut(vps.size(), 0);
  if (!job.grid || !job.has_scenario || !job.scenario.vehicle.can_reverse || vps.empty())
    return shut;
  const motion::HybridAStar astar(*job.grid, job.scenario.vehicle, options);
  const Pose2 start{job.scenario.start.x - job.origin.x(), job.scenario.start.y - job.origin.y(),
                    job.scenario.start.yaw};
  // Viewpoints lie close together (one every few metres along a street): a check that meets a
  // state an earlier one got out from stops there. Checks run in fixed chunks, each reading
  // what the chunks before it found, so that the flags do not depend on the thread count.
  motion::EscapeMemo memo(job.grid->geometry().size(), options.heading_bins);
  std::vector<std::vector<std::int64_t>> reached(kShutInChunk);
  for (std::size_t begin = 0; begin < vps.size(); begin += kShutInChunk) {
    const std::size_t count = std::min(kShutInChunk, vps.size() - begin);
    parallel_for(count, threads, [&](std::size_t i) {
      const std::size_t k = begin + i;
      reached[i].clear();
      shut[k] =
          astar.shut_in(vps[k].sensor.head<2>(), start, kShutInExpansions, stop, &memo, &reached[i])
              ? 1
              : 0;
    });
    for (std::size_t i = 0; i < count; ++i) memo.add(reached[i]);
  }
  return shut;
}

std::size_t drop_shut_in(MapJob& job, const motion::HybridAStarOptions& options, int threads,
                         const StopCondition& stop) {
  if (!job.viewpoints) return 0;
  auto& vs = *job.viewpoints;
  const std::vector<char> shut = shut_in_flags(job, vs.viewpoints, options, threads, stop);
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
