#pragma once
// The files that show a map job and a plan: occupancy.bt, navigability.pgm + .yaml,
// viewpoints.json and map.png for the map job; plan.json, waypoints.csv, plan.gpkg,
// route.geojson, route.gpx (georeferenced plans), plan.png, plan.svg and timings.json for a plan.
// Each set is written all or nothing (io::OutputSet) and is deterministic: the same plan gives the
// same bytes (timings.json aside). docs/formats.md describes every file.
//
// This unit sits above planner/ (it reads planner::Plan and planner::MapJob), beside tools/; it
// is its own library (scantour_plan_files), so that planner.hpp and map_job.hpp carry no io
// types and the io library itself stays below every other layer.

#include <string>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/status.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/map_io.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/plan.hpp"

namespace scantour::io {

/// How the map pictures are drawn.
struct PictureOptions {
  /// The members of this JSON object text join plan.json's (a campaign's `tiles`); empty: none.
  /// A member plan.json has already is an error.
  std::string extra_plan_members;
  /// A tile grid to draw over the map (a campaign's cores; scan frame).
  std::vector<std::pair<Vec2d, Vec2d>> grid_lines;
  /// Draw the whole map. By default a job with a scenario is drawn cropped to its work area:
  /// the POIs, the start, the drive and the stops (the viewpoints too when there is no drive),
  /// with a margin of a tenth of the area's larger side and at least 4 m; a map whose work area
  /// covers 80% of its width and of its height is drawn whole.
  bool whole_map = false;
  /// A plan's picture: also draw the candidate viewpoints the plan did not choose, pale and
  /// without sight lines (`plan --show-candidates`). By default only the stops are drawn.
  bool show_candidates = false;
  /// Map sheets of plan.png (`plan --sheets N`, `--sheet-size M`; io/map_sheets.hpp): N x N
  /// sheets, or squares of M metres; plan-sheets.png (the overview) and plan-sheet-r<R>c<C>.png.
  /// 0: none.
  int sheets = 0;
  double sheet_size = 0.0;
  bool any_sheets() const { return sheets > 0 || sheet_size > 0.0; }
};

/// Writes occupancy.bt, navigability.pgm + .yaml, viewpoints.json (with a scenario) and map.png
/// into `dir`; checks every target before it writes any.
Status write_map_outputs(const planner::MapJob& job, const std::string& dir, Overwrite overwrite,
                         const PictureOptions& pictures = {});

/// What the map picture of the job shows, with an optional drive and numbered stops (local
/// frame): the reachable area (the start's component of passable cells) shaded apart, the
/// nearest navigable cells ringed when the start is not navigable, a legend.
MapDrawing map_drawing(const planner::MapJob& job, const std::vector<PathPose>& drive = {},
                       const std::vector<Vec2d>& stops = {}, const PictureOptions& pictures = {});
/// The map picture as PNG bytes.
Result<std::string> map_picture(const planner::MapJob& job, const std::vector<PathPose>& drive = {},
                                const std::vector<Vec2d>& stops = {},
                                const PictureOptions& pictures = {});

/// The viewpoints, POIs and visibility as JSON text (scan frame coordinates).
std::string viewpoints_json(const planner::MapJob& job);

/// The plan's files: plan.json, waypoints.csv, plan.gpkg (in the scenario's EPSG code, else a
/// local engineering CRS), route.geojson, route.gpx (with an EPSG code), plan.png and plan.svg (all
/// deterministic: the same inputs and seed give the same bytes) and timings.json (stage timings),
/// into `dir`. The pictures' title gives the stops, length, status and gap.
Status write_plan(const planner::Plan& plan, const planner::MapJob& job, const std::string& dir,
                  Overwrite overwrite, const PictureOptions& pictures = {});
/// The names of the files write_plan writes for a plan of `scenario` in mode `observe`
/// (timings.json aside): plan.json, waypoints.csv, plan.gpkg, with an `epsg` code route.geojson,
/// stops.geojson, observations.geojson (drive-by plans) and route.gpx, then plan.png, plan.svg.
/// With map sheets (`pictures`): plan-sheets.png and, for N x N sheets, the sheets' names (a
/// sheet size's count is known only once the plan is).
std::vector<std::string> plan_file_names(const Scenario& scenario, ObserveMode observe,
                                         const PictureOptions& pictures = {});
/// Before the work: whether write_plan could write those files into `dir` (OutputSet::expect
/// and check): a folder in the way, or with Overwrite::kNo a file of one of those names
/// already there, is an error naming it. With map sheets by size and Overwrite::kNo, so is any
/// plan-sheet-*.png there.
Status check_plan_folder(const std::string& dir, Overwrite overwrite, const Scenario& scenario,
                         ObserveMode observe, const PictureOptions& pictures = {});
/// What plan.png shows (the map job's drawing with the drive, the stops and the plan's title).
MapDrawing plan_drawing(const planner::Plan& plan, const planner::MapJob& job,
                        const PictureOptions& pictures = {});
/// plan.json's text; `extra_members` as PictureOptions::extra_plan_members.
Result<std::string> plan_json(const planner::Plan& plan, const planner::MapJob& job,
                              const std::string& extra_members);
std::string plan_json(const planner::Plan& plan, const planner::MapJob& job);
/// timings.json's text: the stage timings, and what became of each stage (computed or read
/// back from stored artefacts).
std::string timings_json(const planner::Plan& plan);

}  // namespace scantour::io
