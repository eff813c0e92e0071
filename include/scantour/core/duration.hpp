#pragma once
// The duration model (docs/algorithms.md, "The duration model"), in one place: what a driven
// path takes, from the scenario's `time:` numbers. The plan's durations (plan.json's duration_s)
// and the search's arc costs under `--cost time` both come from here.
//
//   leg        (forward + reverse metres) / speed + gear changes * gear_change_seconds
//              speed: survey_speed on a leg that observes something while driving, else
//              transit_speed
//   stop       stop_seconds, at the end of each leg that enters a stop
//   drive      the legs, the stops and shift_overhead_seconds once
//
// A path's metres are the chords between its poses; its gear changes are the poses whose gear
// differs from the pose before (the first pose's gear means nothing, as in PathPose).

#include <cstddef>
#include <span>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/scenario.hpp"

namespace scantour {

/// What a path drives: metres forward and in reverse, and the switches between them.
struct PathMotion {
  double forward = 0.0, reverse = 0.0;  ///< m
  int gear_changes = 0;
  double length() const { return forward + reverse; }
};

/// The chords between the poses, by the gear of the segment (the later pose's `reverse`).
PathMotion measure_path(std::span<const PathPose> path);

struct DurationModel {
  double survey_speed = 3.0, transit_speed = 3.0;  ///< m/s, > 0
  double stop_seconds = 0.0, gear_change_seconds = 0.0, shift_overhead_seconds = 0.0;

  /// The scenario's `time:` with its defaults resolved (survey: vehicle.speed; transit: survey).
  static DurationModel from(const Scenario& scenario);
  double max_speed() const { return survey_speed > transit_speed ? survey_speed : transit_speed; }
  double speed(bool surveying) const { return surveying ? survey_speed : transit_speed; }
  /// Seconds to drive `m` (no stop time).
  double drive_seconds(const PathMotion& m, bool surveying) const;
  /// Seconds to drive `path` (no stop time).
  double drive_seconds(std::span<const PathPose> path, bool surveying) const {
    return drive_seconds(measure_path(path), surveying);
  }
  /// A lower bound of drive_seconds() of any path at least `metres` long.
  double lower_bound_seconds(double metres) const { return metres / max_speed(); }
};

}  // namespace scantour
