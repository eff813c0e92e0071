// The fleet's shifts (planner/shifts.hpp): the drive's nodes as a tour::SplitProblem, the split,
// and what it gives back to the plan (its shifts, and the POIs they leave out).

#include "scantour/planner/shifts.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "scantour/core/duration.hpp"
#include "scantour/core/text.hpp"
#include "scantour/tour/split.hpp"

namespace scantour::planner {
namespace {

/// The drive's nodes (scan frame) and what a shift over them needs from the plan.
struct DriveNodes {
  std::vector<Vec2d> at;
  std::vector<int> stop;  ///< into Plan::stops; -1 for a pass-by node
  bool closed = false;    ///< a leg back to the start after the last node
};

DriveNodes drive_nodes(const Plan& plan, const Vec3d& origin) {
  DriveNodes n;
  const std::size_t r = plan.stops.size() + plan.pass_by.size();
  for (std::size_t k = 0; k < r && k < plan.legs.size(); ++k) {
    const PathPose& p = plan.drive[plan.legs[k].last_pose];
    n.at.emplace_back(p.x + origin.x(), p.y + origin.y());
    n.stop.push_back(plan.legs[k].stop);
  }
  n.closed = plan.legs.size() > n.at.size();
  return n;
}

bool same_place(const Pose2& a, const Pose2& b) {
  return std::hypot(a.x - b.x, a.y - b.y) < 1e-6;
}

/// Per vehicle: whether it uses the tour's first leg (its depot is the start) and its last (its
/// end is the start, and the tour closes there).
struct Transits {
  bool start_leg = false, end_leg = false;
  std::vector<double> out_m, back_m;
};

Transits transits(const Scenario& sc, const FleetVehicle& v, const DriveNodes& n, const Plan& plan,
                  const DurationModel& time, tour::SplitVehicle& h) {
  Transits t;
  const Pose2 end = v.end.value_or(v.depot);
  t.start_leg = same_place(v.depot, sc.start);
  t.end_leg = n.closed && same_place(end, sc.start);
  const std::size_t r = n.at.size();
  for (std::size_t k = 0; k < r; ++k) {
    t.out_m.push_back((n.at[k] - Vec2d(v.depot.x, v.depot.y)).norm());
    t.back_m.push_back((n.at[k] - Vec2d(end.x, end.y)).norm());
    h.from_depot.push_back(t.out_m.back() / time.transit_speed);
    h.to_depot.push_back(t.back_m.back() / time.transit_speed);
  }
  if (t.start_leg) {
    h.from_depot[0] = plan.legs[0].duration;
    t.out_m[0] = plan.legs[0].length;
  }
  if (t.end_leg) {
    h.to_depot[r - 1] = plan.legs[r].duration;
    t.back_m[r - 1] = plan.legs[r].length;
  }
  h.overhead = time.shift_overhead_seconds;
  h.max_shift = v.max_shift_seconds;
  h.shifts = v.shifts;
  return t;
}

/// Why a POI the drive observes is in no shift, from where the drive observes it.
std::string why_left_out(const Plan& plan, const tour::SplitProblem& p, const tour::SplitResult& r,
                         int node, int leg) {
  if (node >= 0 &&
      std::binary_search(r.too_long.begin(), r.too_long.end(), static_cast<std::size_t>(node))) {
    double alone = 1e300;
    for (int v = 0; v < static_cast<int>(p.vehicles.size()); ++v)
      alone = std::min(alone, tour::shift_duration(p, v, static_cast<std::size_t>(node),
                                                   static_cast<std::size_t>(node)));
    return "its stop alone takes " + seconds_text(alone) +
           " with the depot transits and the shift overhead, more than every vehicle's "
           "max_shift_seconds";
  }
  if (node >= 0)
    return "the fleet's shifts cannot hold every stop: its stop is left out, the split keeping "
           "the most priority";
  (void)plan;
  return "it is seen only from the drive on leg " + std::to_string(leg) +
         ", which no shift drives (the tour is cut into shifts there, or the depot is not the "
         "start)";
}

}  // namespace

Status split_into_shifts(const Scenario& sc, const Vec3d& origin, Plan& plan) {
  if (sc.vehicles.empty() || !plan.has_tour()) return Status::Ok();
  const DriveNodes nodes = drive_nodes(plan, origin);
  const std::size_t r = nodes.at.size();
  PlanFleet fleet;
  if (r == 0) {  // no node to drive to: no shift
    plan.fleet = std::move(fleet);
    return Status::Ok();
  }
  fleet.transit_model =
      "straight line at transit speed; the tour's own first and last legs where the depot (end) "
      "is the start";
  const DurationModel time = DurationModel::from(sc);
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t q = 0; q < sc.pois.size(); ++q) index.emplace(sc.pois[q].id, q);
  auto priority = [&](const std::string& id) {
    const auto it = index.find(id);
    return it == index.end() ? 1.0 : sc.pois[it->second].priority.value_or(1.0);
  };
  tour::SplitProblem p;
  p.node_value.assign(r, 0.0);
  p.leg_value.assign(r == 0 ? 0 : r - 1, 0.0);
  for (std::size_t k = 0; k < r; ++k) {
    const int s = nodes.stop[k];
    p.service.push_back(s >= 0 ? time.stop_seconds : 0.0);
    if (k + 1 < r) p.leg.push_back(plan.legs[k + 1].duration);
    if (s >= 0)
      for (const auto& id : plan.stops[static_cast<std::size_t>(s)].observes)
        p.node_value[k] += priority(id);
  }
  // Drive-by POIs: an inner leg's count when both its ends are in one shift; the tour's first
  // and last legs' are the first and last node's (a shift there drives them where its depot is
  // the start; elsewhere the split counts them all the same, and the POIs are reported left out).
  for (const auto& o : plan.observations) {
    if (!o.while_driving || o.leg < 0) continue;
    const auto leg = static_cast<std::size_t>(o.leg);
    if (leg == 0)
      p.node_value[0] += priority(o.poi);
    else if (leg < r)
      p.leg_value[leg - 1] += priority(o.poi);
    else
      p.node_value[r - 1] += priority(o.poi);
  }
  std::vector<Transits> tr;
  for (const FleetVehicle& v : sc.vehicles) {
    p.vehicles.emplace_back();
    tr.push_back(transits(sc, v, nodes, plan, time, p.vehicles.back()));
  }
  auto split = tour::split_tour(p);
  if (!split.ok()) return split.status().with_context("vehicles");
  const tour::SplitBound bound = tour::split_bound(p);
  fleet.bound_shifts = bound.shifts;
  fleet.bound_duration = bound.duration;
  fleet.kept_every_node = split->left_out.empty();
  // The shifts, and the POIs each is the first to observe (at its stops, from the legs it drives).
  std::vector<char> covered(sc.pois.size(), 0);
  auto cover = [&](const std::string& id, PlanShift& shift) {
    const auto it = index.find(id);
    if (it == index.end() || covered[it->second]) return;
    covered[it->second] = 1;
    shift.pois.push_back(id);
  };
  for (const tour::SplitShift& s : split->shifts) {
    const Transits& t = tr[static_cast<std::size_t>(s.vehicle)];
    PlanShift shift;
    shift.vehicle = sc.vehicles[static_cast<std::size_t>(s.vehicle)].id;
    shift.shift = s.shift + 1;
    shift.duration = s.duration;
    const tour::SplitVehicle& h = p.vehicles[static_cast<std::size_t>(s.vehicle)];
    shift.transit_out = h.from_depot[s.first];
    shift.transit_back = h.to_depot[s.last];
    shift.out_is_leg = s.first == 0 && t.start_leg;
    shift.back_is_leg = s.last + 1 == r && t.end_leg;
    shift.first_leg = s.first + 1;
    shift.end_leg = s.last + 1;
    shift.length = t.out_m[s.first] + t.back_m[s.last];
    for (std::size_t k = s.first + 1; k <= s.last; ++k) shift.length += plan.legs[k].length;
    for (std::size_t k = s.first; k <= s.last; ++k) {
      const int st = nodes.stop[k];
      if (st < 0) continue;
      shift.stops.push_back(st);
      for (const auto& id : plan.stops[static_cast<std::size_t>(st)].observes) cover(id, shift);
      for (const auto& id : plan.stops[static_cast<std::size_t>(st)].sees) cover(id, shift);
    }
    auto drives = [&](std::size_t leg) {
      return (leg >= shift.first_leg && leg < shift.end_leg) || (leg == 0 && shift.out_is_leg) ||
             (leg == r && shift.back_is_leg);
    };
    for (const auto& o : plan.observations)
      if (o.while_driving && o.leg >= 0 && drives(static_cast<std::size_t>(o.leg)))
        cover(o.poi, shift);
    fleet.duration += shift.duration;
    fleet.length += shift.length;
    fleet.shifts.push_back(std::move(shift));
  }
  std::vector<int> node_of_stop(plan.stops.size(), -1);
  for (std::size_t k = 0; k < r; ++k)
    if (nodes.stop[k] >= 0)
      node_of_stop[static_cast<std::size_t>(nodes.stop[k])] = static_cast<int>(k);
  for (std::size_t k : split->left_out)
    if (nodes.stop[k] >= 0) fleet.left_out_stops.push_back(nodes.stop[k]);
  // What the drive observes and no shift covers: unobserved for want of capacity.
  for (std::size_t s = 0; s < plan.stops.size(); ++s)
    for (const auto& id : plan.stops[s].observes)
      if (const auto it = index.find(id); it != index.end() && !covered[it->second]) {
        covered[it->second] = 1;
        plan.unobserved.push_back({id, UnobservedReason::kNoCapacity,
                                   why_left_out(plan, p, *split, node_of_stop[s], -1)});
      }
  for (const auto& o : plan.observations)
    if (const auto it = index.find(o.poi); it != index.end() && !covered[it->second]) {
      covered[it->second] = 1;
      plan.unobserved.push_back(
          {o.poi, UnobservedReason::kNoCapacity, why_left_out(plan, p, *split, -1, o.leg)});
    }
  plan.fleet = std::move(fleet);
  return Status::Ok();
}

}  // namespace scantour::planner
