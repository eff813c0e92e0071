#include "scantour/planner/plan.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "scantour/core/text.hpp"

namespace scantour::planner {

const char* to_string(Method m) {
  switch (m) {
    case Method::kPaper:
      return "paper";
    case Method::kOurs:
      return "ours";
  }
  return "?";
}

const char* to_string(CostKind c) {
  return c == CostKind::kTime ? "time" : "length";
}

std::ostream& operator<<(std::ostream& os, Method m) {
  return os << to_string(m);
}

const char* to_string(UnobservedReason r) {
  switch (r) {
    case UnobservedReason::kInsideObstacle:
      return "inside_obstacle";
    case UnobservedReason::kOutOfRange:
      return "out_of_range";
    case UnobservedReason::kNotReachable:
      return "not_reachable";
    case UnobservedReason::kOccluded:
      return "occluded";
    case UnobservedReason::kNoStandingRoom:
      return "no_standing_room";
    case UnobservedReason::kNoDrive:
      return "no_drive";
    case UnobservedReason::kTimeLimit:
      return "time_limit";
    case UnobservedReason::kNoCapacity:
      return "no_capacity";
  }
  return "?";
}

std::ostream& operator<<(std::ostream& os, UnobservedReason r) {
  return os << to_string(r);
}

UnobservedReason to_reason(visibility::Unobservable u) {
  switch (u) {
    case visibility::Unobservable::kInsideObstacle:
      return UnobservedReason::kInsideObstacle;
    case visibility::Unobservable::kOutOfRange:
      return UnobservedReason::kOutOfRange;
    case visibility::Unobservable::kNotReachable:
      return UnobservedReason::kNotReachable;
    case visibility::Unobservable::kOccluded:
      return UnobservedReason::kOccluded;
    case visibility::Unobservable::kNoStandingRoom:
      return UnobservedReason::kNoStandingRoom;
  }
  return UnobservedReason::kNotReachable;
}

PlanSummary Plan::summary() const {
  PlanSummary s;
  s.complete = complete();
  s.method = method;
  s.tour_status = tour_status;
  s.proved = proof.proved();
  s.stops = stops.size();
  s.length = length;
  s.cost = cost;
  s.duration = duration;
  s.bound = bound;
  s.gap = gap;
  s.observe = observe;
  s.pois = pois;
  s.unobserved = unobserved.size();
  s.arcs_planned = arcs_planned;
  s.seconds = seconds.total;
  s.time_limit_hit = time_limit_hit;
  s.unplanned_legs = unplanned_legs();
  return s;
}

std::string PlanSummary::brief_report() const {
  std::ostringstream r;
  r << std::fixed << std::setprecision(2) << (complete ? "complete" : "partial") << " plan ("
    << method << "): " << count_text(stops, "stop") << ", " << length << " m, cost " << cost
    << ", tour " << tour::to_string(tour_status) << (proved ? " (proved)" : "")
    << (observe == ObserveMode::kDrive ? ", stop-and-go gap " : ", gap ") << 100.0 * gap << "%, "
    << pois - std::min(pois, unobserved) << "/" << pois << " POIs observed, "
    << count_text(arcs_planned, "arc") << ", " << seconds_text(seconds);
  if (!time_limit_hit.empty()) r << ", time limit hit in " << time_limit_hit;
  if (unplanned_legs) r << ", " << unplanned_legs << " legs not planned";
  return r.str();
}

namespace {

std::string number(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

Status contradiction(const std::string& what) {
  return Status::Internal("the plan contradicts itself: " + what);
}

}  // namespace

Status check_consistency(const Plan& plan) {
  const bool drive = plan.observe == ObserveMode::kDrive;
  const std::string cost_name = drive ? "the stop-and-go tour's cost" : "the cost";
  // (A plan cancelled after its tour stage was cut short says cancelled.)
  if (plan.time_limit_hit == "tour" && plan.tour_status != tour::TourStatus::kBudgetSpent &&
      plan.tour_status != tour::TourStatus::kCancelled)
    return contradiction(
        "the time limit cut the tour stage short (time_limit_hit: tour), yet "
        "the tour's status is " +
        std::string(tour::to_string(plan.tour_status)) + ", not budget_spent");
  if (!plan.has_tour()) return Status::Ok();
  if (const std::size_t u = plan.unplanned_legs();
      u && plan.tour_status != tour::TourStatus::kBudgetSpent &&
      plan.tour_status != tour::TourStatus::kCancelled)
    return contradiction(std::to_string(u) + " legs were not planned, yet the tour's status is " +
                         std::string(tour::to_string(plan.tour_status)) + ", not budget_spent");
  const double cost = plan.bounded_cost(), bound = plan.bound, gap = plan.gap;
  if (!std::isfinite(cost) || !std::isfinite(plan.cost) || !std::isfinite(bound) ||
      !std::isfinite(gap))
    return contradiction("a number is not finite: cost " + number(plan.cost) + ", " + cost_name +
                         " " + number(cost) + ", bound " + number(bound) + ", gap " + number(gap));
  const double tol = 1e-9 * std::max(1.0, std::abs(cost));
  if (bound > cost + tol)
    return contradiction(cost_name + " " + number(cost) + " is below its lower bound " +
                         number(bound) + " (" + plan.bound_method +
                         "): the bound is wrong (a bug in scantour; please report it)");
  const double want = cost > 0.0 ? (cost - bound) / cost : 0.0;
  if (std::abs(gap - want) > 1e-9)
    return contradiction("the gap " + number(gap) +
                         " is not (cost - bound) / cost = " + number(want) + " for " + cost_name +
                         " " + number(cost) + " and the bound " + number(bound));
  if (plan.tour_status == tour::TourStatus::kOptimal &&
      (gap != 0.0 || std::abs(bound - cost) > tol))
    return contradiction("the tour is optimal, yet " + cost_name + " " + number(cost) +
                         " and the bound " + number(bound) + " differ (gap " + number(gap) + ")");
  return Status::Ok();
}

}  // namespace scantour::planner
