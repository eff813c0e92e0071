#pragma once
// The Python module's inputs (python/module.cpp): a cloud as a path or an (N, 3) numpy array, a
// scenario as a path or a dict, the planner's options from keyword arguments, and a Status as
// the Python exception it stands for. docs/python.md describes the API.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <vector>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"
#include "scantour/planner/planner.hpp"

namespace scantour::python {

namespace py = pybind11;

/// Raises the Python exception for a failed Status: ValueError for bad input (kInvalidInput,
/// kUnsupported), OSError for the file system (kIoError), TimeoutError for a spent budget,
/// RuntimeError otherwise; the message is the C++ one.
[[noreturn]] void raise(const Status& s);

/// Whether `h` names a file: a str or an os.PathLike (bytes too).
bool is_path(const py::handle& h);
/// The file name `h` holds (os.fsdecode(os.fspath(h))).
std::string to_path(const py::handle& h);

/// A cloud given as points in memory: an (N, 3) array of finite numbers in the scenario's frame,
/// cleaned as a scan file's points are (zero returns dropped, the local origin chosen), named
/// `source` in the plan's files. Raises ValueError naming the problem (shape, type, a NaN).
struct ArrayCloud {
  cloud::PointCloud cloud;
  std::vector<double> xyz;  ///< the points as given (scan frame), for 2-D POIs' heights
};
ArrayCloud array_cloud(const py::handle& obj, const std::string& source);

/// The points of a scan file as the planner reads them: an (N, 3) float64 array in the file's
/// frame, without the returns the planner drops (NaN or infinite coordinates, exactly (0, 0, 0)).
py::array_t<double> read_cloud(const std::string& path);

/// The scenario, completed as the command completes it (planner::complete_scenario): `scenario`
/// a path or a dict of the file's keys; `pois` a POI file that replaces the scenario's POIs (the
/// CLI's --pois; None: the scenario's own); `scan` the cloud's file (empty for an array, whose
/// points are `points`). complete_scenario's warnings become Python UserWarnings.
Scenario read_scenario_arg(const py::handle& scenario, const py::handle& pois,
                           const std::string& scan, const std::vector<double>* points);

/// The planner's options from plan()'s keyword arguments, as `scantour plan` sets them from its
/// flags (a time limit also bounds the tour stage; the default, 3600 s, the whole plan only).
struct PlanArgs {
  std::uint64_t seed = 1;
  std::optional<double> time_limit;
  int threads = 2;
  std::optional<std::string> observe;  ///< "stops" or "drive"; unset: the scenario's
  std::string method = "ours";
  std::string cost = "length";
  bool smooth = true;
  bool pass_by = true;
  std::optional<double> resolution;
};
planner::PlannerOptions planner_options(const PlanArgs& a);

}  // namespace scantour::python
