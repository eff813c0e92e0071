#pragma once
// A plan and its parts: what scantour::planner::Planner returns (the stops, the drive, the
// observations, the POIs left unobserved and why, the tour's status, bound and proof, the
// stage timings). Plain data: the files that show a plan are written by io/plan_files.hpp.

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/geometry.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/motion/smoother.hpp"
#include "scantour/tour/solvers.hpp"
#include "scantour/visibility/viewpoints.hpp"

namespace scantour::planner {

/// The tour method: the paper's (Gehrung et al.'s Algorithm 1, then 2-opt) or ours (the search
/// over subset and order, and the exhaustive proof on small problems). Spelt "paper" and "ours"
/// in plan.json and on the command line.
enum class Method { kPaper, kOurs };
const char* to_string(Method m);
std::ostream& operator<<(std::ostream& os, Method m);

/// What the tour search minimises (`--cost`): the planner's cost of the arcs (metres with its
/// penalties, the default and the paper's), or time (seconds, tour::TimeCost over the
/// scenario's duration model). Spelt "length" and "time".
enum class CostKind { kLength, kTime };
const char* to_string(CostKind c);

/// Why a POI is left unobserved. The first five come from the visibility stage
/// (visibility::Unobservable: kOutOfRange only when no position in range exists, kNotReachable
/// when positions in range exist but cannot be reached, kNoStandingRoom never in drive mode);
/// kNoDrive: the viewpoints that see it cannot be reached by a drive (the message names the
/// viewpoint nearest the start and the cell that blocks it); kTimeLimit: the tour stage's time ran
/// out before a tour was found; kNoCapacity: the fleet's shifts (scenario `vehicles:`) leave it
/// out (its stop fits no shift alone, the fleet has too few shifts, or it is seen only from a
/// leg between two shifts). Spelt as in plan.json: inside_obstacle, out_of_range,
/// not_reachable, occluded, no_standing_room, no_drive, time_limit, no_capacity.
enum class UnobservedReason {
  kInsideObstacle,
  kOutOfRange,
  kNotReachable,
  kOccluded,
  kNoStandingRoom,
  kNoDrive,
  kTimeLimit,
  kNoCapacity,
};
const char* to_string(UnobservedReason r);
std::ostream& operator<<(std::ostream& os, UnobservedReason r);
UnobservedReason to_reason(visibility::Unobservable u);

/// One stop of the drive: a viewpoint, and the POIs it is the first to observe.
struct PlanStop {
  int viewpoint = -1;            ///< index into the map job's viewpoints
  Vec3d sensor = Vec3d::Zero();  ///< scan frame
  double arrival_yaw = 0.0;
  std::vector<std::string> observes;  ///< POI ids first observed here
  std::vector<std::string> sees;      ///< every POI visible from here
};

/// How a POI is observed in a drive-by plan (`observe: drive`).
struct PlanObservation {
  std::string poi;
  bool while_driving = false;
  int stop = -1;              ///< index into Plan::stops when observed at a stop
  int leg = -1;               ///< index into Plan::legs when observed while driving
  double along = 0.0;         ///< m along the drive (its poses) from the start
  Vec3d eye = Vec3d::Zero();  ///< the sensor, scan frame
  double yaw = 0.0;
  double range = 0.0;       ///< m
  double incidence = -1.0;  ///< rad; negative when the POI's surface normal is not known
};

/// A viewpoint the drive passes through without stopping (drive-by plans).
struct PlanPassBy {
  int viewpoint = -1;
  Vec3d sensor = Vec3d::Zero();  ///< scan frame
};

struct PlanLeg {
  double length = 0.0, cost = 0.0;
  /// s: driving the leg's poses and its gear changes (core/duration.hpp), without the stop it
  /// enters.
  double duration = 0.0;
  bool surveying = false;  ///< driven at survey speed (it observes something on the way)
  int gear_changes = 0;
  std::size_t first_pose = 0, last_pose = 0;  ///< into Plan::drive
  int stop = -1;  ///< the stop it enters (into Plan::stops); -1: a pass-by node or the start
  /// False when the time limit ran out before the leg's arc was planned: length and cost are
  /// estimates (the straight line, a lower bound of the cost) and its drive is the straight line.
  bool planned = true;
};

/// One shift of a fleet plan (scenario `vehicles:`; planner/shifts.hpp): a vehicle drives
/// from its depot to the first of a run of consecutive tour nodes, the tour's legs between
/// them, and from the last back to its end depot.
struct PlanShift {
  std::string vehicle;                  ///< FleetVehicle::id
  int shift = 1;                        ///< the vehicle's shift, from 1 in tour order
  double duration = 0.0, length = 0.0;  ///< s, m: the transits, the legs, the stops, overhead
  double transit_out = 0.0, transit_back = 0.0;  ///< s, depot to the first node, last to end
  /// The transits are the tour's own first (last) leg: the depot (end) is the start.
  bool out_is_leg = false, back_is_leg = false;
  /// The tour's legs between its nodes: [first_leg, end_leg) (none when equal).
  std::size_t first_leg = 0, end_leg = 0;
  std::vector<int> stops;         ///< into Plan::stops
  std::vector<std::string> pois;  ///< POIs it is the first shift to observe
};

/// The fleet's shifts and their bounds (Plan::fleet).
struct PlanFleet {
  std::vector<PlanShift> shifts;
  double duration = 0.0, length = 0.0;  ///< the shifts' totals
  std::vector<int> left_out_stops;      ///< into Plan::stops: in no shift
  /// Lower bounds of a split of this tour that keeps every node (tour::split_bound): the fewest
  /// shifts and the least total time; 0 shifts when some stop fits no shift alone.
  int bound_shifts = 0;
  double bound_duration = 0.0;
  /// The split kept every node (stops and pass-by nodes): the bounds then bound it (the gap).
  bool kept_every_node = false;
  /// How the depot transits were timed (docs/algorithms.md, "Shifts: the Split step").
  std::string transit_model;
};

struct UnobservedPoi {
  std::string id;
  UnobservedReason reason = UnobservedReason::kNoDrive;
  std::string message;
};

/// What became of one stage in a plan(): computed, or read back from stored artefacts whose
/// manifest matched (PlannerOptions::artefacts).
struct StageRun {
  std::string
      stage;  ///< "map", "visibility", "pass_by", "arcs", "tour", "proof", "drive_credit", "drive"
  bool reused = false;
  double seconds = 0.0;
  std::string detail;  ///< e.g. "1204 arcs read, 35 planned"
};

struct StageSeconds {
  /// `tour`: the search, its refinement with real arcs and the bound; `proof`: the exhaustive
  /// proof after it (ours only, 0 when it did not run).
  double load = 0, octree = 0, navigability = 0, visibility = 0, tour = 0, proof = 0, drive = 0,
         total = 0;
};

/// What a plan() is doing, for a progress display.
struct ProgressReport {
  /// "load", "map" (occupancy, navigability), "visibility", "tour", "proof", "drive" or "done".
  std::string stage;
  double fraction = 0.0;        ///< of the whole plan, in [0, 1]; never goes back
  double stage_fraction = 0.0;  ///< of this stage, in [0, 1] (0 where it is not known)
  /// An estimate of the stage's seconds left (the tour: from its progress and capped by its
  /// time limit); unset where there is none.
  std::optional<double> seconds_left;
  std::string detail;  ///< e.g. "rounds 120/500, best 151.7"
};

/// Ours: the exhaustive proof after the local search (PlannerOptions::prove_*).
struct PlanProof {
  bool ran = false;
  /// How the exhaustive search ended (when it ran): kOptimal when it went through the whole
  /// search space (the plan's tour is then proved optimal), kBudgetSpent when its steps, arcs
  /// or time ran out first, kCancelled.
  tour::TourStatus status = tour::TourStatus::kInfeasible;
  std::size_t tours_checked = 0;
  std::size_t arcs = 0;  ///< arcs the proof planned
  /// Why a proof that applied was not started (its estimate over its budget); empty otherwise.
  std::string skipped;
  bool proved() const { return ran && status == tour::TourStatus::kOptimal; }
};

/// A plan in brief (in the manner of Ceres' Solver::Summary): what a caller logs.
struct PlanSummary {
  bool complete = false;
  Method method = Method::kOurs;
  tour::TourStatus tour_status = tour::TourStatus::kInfeasible;
  bool proved = false;  ///< by the exhaustive proof
  std::size_t stops = 0;
  /// `bound` and `gap` as the plan's: in a drive-by plan those of its stop-and-go tour.
  double length = 0.0, cost = 0.0, bound = 0.0, gap = 1.0;
  double duration = 0.0;  ///< s
  ObserveMode observe = ObserveMode::kStops;
  std::size_t pois = 0, unobserved = 0;
  std::size_t arcs_planned = 0;
  double seconds = 0.0;
  std::string time_limit_hit;
  std::size_t unplanned_legs = 0;  ///< Plan::unplanned_legs()
  /// One line, e.g. "complete plan (ours): 5 stops, 151.72 m, cost 160.40, tour optimal
  /// (proved), gap 0.00%, 12/12 POIs observed, 412 arcs, 2.81 s" (drive-by plans: "stop-and-go
  /// gap", the gap of the tour the drive-by route came from).
  std::string brief_report() const;
};

struct Plan {
  std::vector<PlanStop> stops;
  /// stops.size() + 1: start -> first ... last -> start; with the scenario's `end: anywhere`
  /// stops.size() (no leg back). Drive-by plans: one more per pass-by node.
  std::vector<PlanLeg> legs;
  std::vector<PathPose> drive;  ///< local frame, smoothed
  /// The drive's smoothing, summed over the legs (before = the planned arcs).
  motion::SmoothingStats smoothing;
  /// Drive-by observation: the mode, how each observed POI is observed, the viewpoints passed
  /// through without a stop, and the stop-and-go plan it started from (its stops and length).
  ObserveMode observe = ObserveMode::kStops;
  std::vector<PlanObservation> observations;
  std::vector<PlanPassBy> pass_by;
  std::size_t stop_and_go_stops = 0;
  double stop_and_go_length = 0.0;
  /// The tour's own cost, every node a stop: `cost` in a stop-and-go plan; in a drive-by plan
  /// the cost of the tour the drive-by credit started from, which `bound` and `gap` bound.
  double stop_and_go_cost = 0.0;
  std::size_t drive_credit_drops = 0;
  std::size_t pass_by_candidates = 0;  ///< pass-by candidates among the viewpoints
  double length = 0.0, cost = 0.0;
  /// What the search minimised; `cost`, `bound` and the legs' costs are seconds with kTime.
  CostKind cost_kind = CostKind::kLength;
  /// The drive's duration by the scenario's model (core/duration.hpp), s: the legs' durations,
  /// the stops' scan time and the shift's overhead, each also kept apart.
  double duration = 0.0;
  double driving_seconds = 0.0, gear_change_seconds = 0.0, stop_seconds = 0.0,
         overhead_seconds = 0.0;
  std::size_t arcs_planned = 0;
  std::size_t arcs_full_graph =
      0;  ///< n (n - 1) / 2 for the n nodes with the start, as the paper counts
  std::vector<UnobservedPoi> unobserved;
  tour::TourStatus tour_status = tour::TourStatus::kInfeasible;
  /// A lower bound of the optimal tour's cost (over the POIs observed), how it was found, and
  /// (cost - bound) / cost, for the cost they bound (bounded_cost()): the plan's `cost` in a
  /// stop-and-go plan; in a drive-by plan the stop-and-go tour's (stop_and_go_cost), since a
  /// drive-by route may cost less than any tour of stops (docs/algorithms.md, "The bound in
  /// drive mode"). tour_status, too, is the stop-and-go tour's.
  double bound = 0.0, gap = 1.0;
  std::string bound_method;
  /// Ours: the cost the search reached before the exhaustive proof (equal to `cost`
  /// when the proof found nothing better), and how the proof went. The plan's tour_status is
  /// the search's, made kOptimal when the proof went through.
  double local_search_cost = 0.0;
  PlanProof proof;
  Method method = Method::kOurs;
  std::uint64_t seed = 1;
  StageSeconds seconds;
  /// The first stage PlannerOptions::time_limit cut short ("tour", "drive-by credit",
  /// "smoothing"), empty when it did not bind.
  std::string time_limit_hit;
  std::size_t pois = 0;  ///< the scenario's POIs
  /// Colocated POIs merged into one for the tour and the pictures (planner/poi_merge.hpp):
  /// each set's ids, the one that stood for the set first; empty when none merged.
  std::vector<std::vector<std::string>> merged_pois;
  double merge_tolerance = 0.0;  ///< m, when some merged
  /// With the scenario's `vehicles:`: the drive cut into shifts (empty without a fleet).
  std::optional<PlanFleet> fleet;
  /// Each stage that ran or was read back, in order (timings.json lists them).
  std::vector<StageRun> stages;
  bool complete() const {
    return unobserved.empty() && tour_status != tour::TourStatus::kInfeasible &&
           unplanned_legs() == 0;
  }
  /// Legs whose arcs the time limit left unplanned (PlanLeg::planned false).
  std::size_t unplanned_legs() const {
    std::size_t k = 0;
    for (const auto& l : legs) k += l.planned ? 0 : 1;
    return k;
  }
  /// Whether the plan holds a tour (its legs; none when no tour was found).
  bool has_tour() const { return !legs.empty(); }
  /// The cost that `bound` and `gap` refer to: `cost`, or stop_and_go_cost in a drive-by plan.
  double bounded_cost() const { return observe == ObserveMode::kDrive ? stop_and_go_cost : cost; }
  PlanSummary summary() const;
};

/// A plan never contradicts itself (issue 28): where it holds a tour, the bound is finite and at
/// most the cost it bounds (1e-9 relative), the gap is (cost - bound) / cost of that cost, and a
/// tour_status optimal has bound == cost and gap 0; a time limit that cut the tour stage short
/// (time_limit_hit "tour") leaves the status budget_spent. Anything else is a bug of the
/// planner: StatusCode::kInternal with a message naming the numbers. Planner::plan() checks
/// every plan before it returns it, and io::write_plan before it writes one.
Status check_consistency(const Plan& plan);

}  // namespace scantour::planner
