#pragma once
// Internal to io/ (scantour_plan_files): what a plan's GIS files hold beyond plan.json, in the
// scan's frame: the layers of plan.gpkg (docs/formats.md, "plan.gpkg"), the drive's heights
// for route.gpx, compass headings, the stops' arrival times.

#include <optional>
#include <vector>

#include "gpkg_writer.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/plan.hpp"

namespace scantour::io::detail {

/// A map yaw (rad, counter-clockwise from +x, the frame's east) as a compass heading: degrees
/// clockwise from +y (grid north), in [0, 360).
double compass_degrees(double yaw);

/// The ground's height (scan frame) under each pose of the plan's drive, from the navigability
/// grid: the pose's cell, else the nearest cell with ground within 5 cells, else the height of
/// the pose before (or after) it. NaN for every pose when the job has no grid or no pose finds
/// ground.
std::vector<double> drive_heights(const planner::Plan& plan, const planner::MapJob& job);
/// The ground's height (scan frame) at a point of the scan frame (as drive_heights finds it for
/// a pose); NaN when no cell within 5 cells has ground.
double ground_height(const planner::MapJob& job, const Vec2d& scan_xy);

/// Seconds from leaving the start to arriving at each stop by the scenario's duration model:
/// the legs' durations before it and stop_seconds at each earlier stop (the shift's overhead
/// left out). Unset for a stop reached after a leg the time limit left unplanned (its duration is
/// an estimate), and for every stop when the legs cannot be matched to the stops.
std::vector<std::optional<double>> stop_arrivals(const planner::Plan& plan,
                                                 const planner::MapJob& job);

/// plan.gpkg's layers, in order: route, stops, pois, observations, start; coordinates in the
/// scan's frame (local + origin).
std::vector<GisLayer> plan_layers(const planner::Plan& plan, const planner::MapJob& job);
/// plan.gpkg's CRS: the scenario's EPSG code, else the local engineering CRS.
GisCrs plan_crs(const planner::MapJob& job);

}  // namespace scantour::io::detail
