// The Python module `scantour` (pybind11): plan() from a scan file or a numpy array and a
// scenario file or dict, the plan as Python objects, and its files written as `scantour plan`
// writes them. docs/python.md describes the API.

#include <Python.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <sstream>

#include "convert.hpp"
#include "scantour/core/version.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"

namespace scantour::python {
namespace {

/// One stop of the plan (scan frame).
struct Stop {
  int order = 0;  ///< 1 for the first stop
  int viewpoint = -1;
  double x = 0, y = 0, z = 0;  ///< the sensor; z its height
  double yaw = 0;              ///< rad, counter-clockwise from +x: the heading on arrival
  std::vector<std::string> observes, sees;
};

/// How a POI is observed (drive-by plans: every observed POI; stop-and-go plans: none).
struct Observation {
  std::string poi;
  bool while_driving = false;
  int stop = -1, leg = -1;
  double along = 0, x = 0, y = 0, z = 0, yaw = 0, range = 0, incidence = -1;
};

struct Unobserved {
  std::string id, reason, message;
};

/// A plan, with the planner that made it (its map job: what write() draws and writes).
struct PyPlan {
  std::shared_ptr<planner::Planner> planner;
  planner::Plan plan;

  const planner::MapJob& job() const { return *planner->job(); }
  std::vector<Stop> stops() const {
    std::vector<Stop> out;
    for (std::size_t k = 0; k < plan.stops.size(); ++k) {
      const planner::PlanStop& s = plan.stops[k];
      out.push_back({static_cast<int>(k + 1), s.viewpoint, s.sensor.x(), s.sensor.y(), s.sensor.z(),
                     s.arrival_yaw, s.observes, s.sees});
    }
    return out;
  }
  std::vector<Observation> observations() const {
    std::vector<Observation> out;
    for (const planner::PlanObservation& o : plan.observations)
      out.push_back({o.poi, o.while_driving, o.stop, o.leg, o.along, o.eye.x(), o.eye.y(),
                     o.eye.z(), o.yaw, o.range, o.incidence});
    return out;
  }
  std::vector<Unobserved> unobserved() const {
    std::vector<Unobserved> out;
    for (const planner::UnobservedPoi& u : plan.unobserved)
      out.push_back({u.id, planner::to_string(u.reason), u.message});
    return out;
  }
  /// (M, 4): x, y (scan frame), yaw, +1 forward / -1 reverse; as plan.json's `drive`.
  py::array_t<double> drive() const {
    const Vec3d& o = job().origin;
    py::array_t<double> a({static_cast<py::ssize_t>(plan.drive.size()), py::ssize_t{4}});
    auto m = a.mutable_unchecked<2>();
    for (std::size_t k = 0; k < plan.drive.size(); ++k) {
      const PathPose& p = plan.drive[k];
      const auto i = static_cast<py::ssize_t>(k);
      m(i, 0) = p.x + o.x();
      m(i, 1) = p.y + o.y();
      m(i, 2) = p.yaw;
      m(i, 3) = p.reverse ? -1.0 : 1.0;
    }
    return a;
  }
  std::vector<std::string> write(const std::string& dir, bool overwrite, bool show_candidates,
                                 bool whole_map, int sheets, double sheet_size) const {
    io::PictureOptions pictures;
    pictures.show_candidates = show_candidates;
    pictures.whole_map = whole_map;
    if (sheets < 0 || sheets > 20) raise(Status::Invalid("sheets must be 0 to 20"));
    if (!(sheet_size >= 0.0) || (sheet_size > 0.0 && sheet_size < 1.0))
      raise(Status::Invalid("sheet_size must be 0 (none) or at least 1 m"));
    if (sheets > 0 && sheet_size > 0.0)
      raise(Status::Invalid("give sheets or sheet_size, not both"));
    pictures.sheets = sheets;
    pictures.sheet_size = sheet_size;
    Status s;
    {
      py::gil_scoped_release release;
      s = io::write_plan(plan, job(), dir, overwrite ? io::Overwrite::kYes : io::Overwrite::kNo,
                         pictures);
    }
    if (!s.ok()) {
      // The command's advice in Python's words.
      std::string m = s.message();
      if (const auto k = m.find("--overwrite"); k != std::string::npos)
        m.replace(k, 11, "overwrite=True");
      raise(Status(s.code(), m));
    }
    auto names = io::plan_file_names(job().scenario, plan.observe, pictures);
    if (sheets == 0 && sheet_size > 0.0) {  // by size: the sheets written, in their order
      std::vector<std::string> written;
      for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().filename().string().rfind("plan-sheet-", 0) == 0)
          written.push_back(e.path().filename().string());
      std::sort(written.begin(), written.end());
      names.insert(names.end(), written.begin(), written.end());
    }
    names.push_back("timings.json");
    return names;
  }
};

/// Runs the planner with the GIL released. Progress reaches `progress` (stage, fraction; a
/// false return cancels) with the GIL held, and so does Ctrl-C: a pending signal cancels the
/// plan and its exception (KeyboardInterrupt) is raised when plan() returns.
PyPlan run_planner(Scenario scenario, const planner::PlannerOptions& options,
                   const py::object& progress, const std::string& scan,
                   std::optional<cloud::PointCloud> cloud) {
  PyPlan out;
  out.planner = std::make_shared<planner::Planner>(std::move(scenario), options);
  std::optional<py::error_already_set> pending;
  out.planner->set_progress_report([&](const planner::ProgressReport& r) {
    py::gil_scoped_acquire gil;
    if (pending) return false;
    if (PyErr_CheckSignals() != 0) {
      pending.emplace();
      return false;
    }
    if (progress.is_none()) return true;
    try {
      const py::object v = progress(r.stage, r.fraction);
      return v.is_none() || v.cast<bool>();
    } catch (py::error_already_set& e) {
      pending.emplace(std::move(e));
      return false;
    }
  });
  Result<planner::Plan> plan = Status::Internal("not planned");
  {
    py::gil_scoped_release release;
    plan = cloud ? out.planner->plan(std::move(*cloud)) : out.planner->plan(scan);
  }
  out.planner->set_progress_report(nullptr);
  if (pending) throw std::move(*pending);
  if (!plan.ok()) raise(plan.status());
  out.plan = std::move(plan).value();
  return out;
}

PyPlan plan(const py::object& cloud, const py::object& scenario, const py::object& pois,
            const PlanArgs& args, const std::optional<std::string>& source,
            const py::object& progress) {
  const planner::PlannerOptions options = planner_options(args);
  if (is_path(cloud)) {
    const std::string scan = to_path(cloud);
    Scenario s = read_scenario_arg(scenario, pois, scan, nullptr);
    return run_planner(std::move(s), options, progress, scan, std::nullopt);
  }
  ArrayCloud a = array_cloud(cloud, source.value_or("numpy array"));
  Scenario s = read_scenario_arg(scenario, pois, "", &a.xyz);
  return run_planner(std::move(s), options, progress, "", std::move(a.cloud));
}

/// The scenario completed as plan() completes it, as YAML text (io::format_scenario).
std::string scenario_yaml(const py::object& scenario, const py::object& cloud,
                          const py::object& pois) {
  if (cloud.is_none() || is_path(cloud))
    return io::format_scenario(
        read_scenario_arg(scenario, pois, cloud.is_none() ? "" : to_path(cloud), nullptr));
  const ArrayCloud a = array_cloud(cloud, "numpy array");
  return io::format_scenario(read_scenario_arg(scenario, pois, "", &a.xyz));
}

std::string repr(const PyPlan& p) {
  std::ostringstream s;
  s << "<scantour.Plan " << p.plan.summary().brief_report() << ">";
  return s.str();
}

void bind_parts(py::module_& m) {
  py::class_<Stop>(m, "Stop", "A stop of the plan, in the scenario's (scan) frame.")
      .def_readonly("order", &Stop::order, "1 for the first stop")
      .def_readonly("viewpoint", &Stop::viewpoint, "the candidate viewpoint's index")
      .def_readonly("x", &Stop::x)
      .def_readonly("y", &Stop::y)
      .def_readonly("z", &Stop::z, "the sensor's height (scan frame)")
      .def_readonly("yaw", &Stop::yaw, "heading on arrival, rad counter-clockwise from +x")
      .def_readonly("observes", &Stop::observes, "POI ids first observed here")
      .def_readonly("sees", &Stop::sees, "every POI visible from here")
      .def("__repr__", [](const Stop& s) {
        std::ostringstream o;
        o << "<scantour.Stop " << s.order << " at (" << s.x << ", " << s.y << "), yaw " << s.yaw
          << ", observes " << s.observes.size() << " POIs>";
        return o.str();
      });
  py::class_<Observation>(m, "Observation", "How a POI is observed (drive-by plans).")
      .def_readonly("poi", &Observation::poi)
      .def_readonly("while_driving", &Observation::while_driving)
      .def_readonly("stop", &Observation::stop, "index into Plan.stops, or -1")
      .def_readonly("leg", &Observation::leg, "index of the leg driven, or -1")
      .def_readonly("along", &Observation::along, "m along the drive from the start")
      .def_readonly("x", &Observation::x)
      .def_readonly("y", &Observation::y)
      .def_readonly("z", &Observation::z)
      .def_readonly("yaw", &Observation::yaw)
      .def_readonly("range", &Observation::range)
      .def_readonly("incidence", &Observation::incidence, "rad; -1 when the normal is unknown")
      .def("__repr__", [](const Observation& o) {
        std::ostringstream s;
        s << "<scantour.Observation " << o.poi << " "
          << (o.while_driving ? "while driving, leg " + std::to_string(o.leg)
                              : "at stop " + std::to_string(o.stop))
          << ", range " << o.range << " m>";
        return s.str();
      });
  py::class_<Unobserved>(m, "Unobserved", "A POI the plan does not observe, and why.")
      .def_readonly("id", &Unobserved::id)
      .def_readonly("reason", &Unobserved::reason, "as plan.json: occluded, no_drive, ...")
      .def_readonly("message", &Unobserved::message)
      .def("__repr__", [](const Unobserved& u) {
        return "<scantour.Unobserved " + u.id + ": " + u.reason + ">";
      });
}

void bind_plan(py::module_& m) {
  using P = PyPlan;
  py::class_<P>(m, "Plan", "A plan: stops, drive, unobserved POIs; write() writes its files.")
      .def_property_readonly("complete", [](const P& p) { return p.plan.complete(); })
      .def_property_readonly("status",
                             [](const P& p) { return p.plan.complete() ? "complete" : "partial"; })
      .def_property_readonly("tour_status",
                             [](const P& p) { return tour::to_string(p.plan.tour_status); })
      .def_property_readonly("proved_optimal", [](const P& p) { return p.plan.proof.proved(); })
      .def_property_readonly("method", [](const P& p) { return to_string(p.plan.method); })
      .def_property_readonly("observe", [](const P& p) { return to_string(p.plan.observe); })
      .def_property_readonly("seed", [](const P& p) { return p.plan.seed; })
      .def_property_readonly(
          "length", [](const P& p) { return p.plan.length; }, "m")
      .def_property_readonly("cost", [](const P& p) { return p.plan.cost; })
      .def_property_readonly("bound", [](const P& p) { return p.plan.bound; })
      .def_property_readonly("gap", [](const P& p) { return p.plan.gap; })
      .def_property_readonly(
          "duration", [](const P& p) { return p.plan.duration; }, "s")
      .def_property_readonly("seconds", [](const P& p) { return p.plan.seconds.total; })
      .def_property_readonly("time_limit_hit",
                             [](const P& p) -> std::optional<std::string> {
                               if (p.plan.time_limit_hit.empty()) return std::nullopt;
                               return p.plan.time_limit_hit;
                             })
      .def_property_readonly("pois", [](const P& p) { return p.plan.pois; })
      .def_property_readonly("stops", &P::stops)
      .def_property_readonly("observations", &P::observations)
      .def_property_readonly("unobserved", &P::unobserved)
      .def_property_readonly("drive", &P::drive,
                             "(M, 4) array: x, y (scan frame), yaw, +1 forward / -1 reverse")
      .def_property_readonly("local_origin",
                             [](const P& p) {
                               const Vec3d& o = p.job().origin;
                               return py::make_tuple(o.x(), o.y(), o.z());
                             })
      .def_property_readonly("summary", [](const P& p) { return p.plan.summary().brief_report(); })
      .def(
          "plan_json", [](const P& p) { return io::plan_json(p.plan, p.job()); },
          "plan.json's text")
      .def("write", &P::write, py::arg("dir"), py::arg("overwrite") = false,
           py::arg("show_candidates") = false, py::arg("whole_map") = false, py::arg("sheets") = 0,
           py::arg("sheet_size") = 0.0,
           "Writes plan.json, waypoints.csv, plan.png, ... into dir as `scantour plan -o DIR` "
           "does (sheets, sheet_size: its --sheets, --sheet-size); returns the file names. An "
           "existing file is an error unless overwrite.")
      .def("__repr__", &repr);
}

}  // namespace
}  // namespace scantour::python

PYBIND11_MODULE(scantour, m) {
  namespace sp = scantour::python;
  m.doc() = "scantour: tour planning for mobile laser scanning (docs/python.md)";
  m.attr("__version__") = scantour::kVersion;
  sp::bind_parts(m);
  sp::bind_plan(m);
  m.def(
      "plan",
      [](const sp::py::object& cloud, const sp::py::object& scenario, const sp::py::object& pois,
         std::uint64_t seed, std::optional<double> time_limit, int threads,
         std::optional<std::string> observe, std::string method, std::string cost, bool smooth,
         bool pass_by, std::optional<double> resolution, std::optional<std::string> source,
         const sp::py::object& progress) {
        sp::PlanArgs a;
        a.seed = seed;
        a.time_limit = time_limit;
        a.threads = threads;
        a.observe = std::move(observe);
        a.method = std::move(method);
        a.cost = std::move(cost);
        a.smooth = smooth;
        a.pass_by = pass_by;
        a.resolution = resolution;
        return sp::plan(cloud, scenario, pois, a, source, progress);
      },
      sp::py::arg("cloud"), sp::py::arg("scenario"), sp::py::kw_only(),
      sp::py::arg("pois") = sp::py::none(), sp::py::arg("seed") = 1,
      sp::py::arg("time_limit") = sp::py::none(), sp::py::arg("threads") = 2,
      sp::py::arg("observe") = sp::py::none(), sp::py::arg("method") = "ours",
      sp::py::arg("cost") = "length", sp::py::arg("smooth") = true, sp::py::arg("pass_by") = true,
      sp::py::arg("resolution") = sp::py::none(), sp::py::arg("source") = sp::py::none(),
      sp::py::arg("progress") = sp::py::none(),
      "Plans the drive. cloud: a scan file's path or an (N, 3) array of points in the "
      "scenario's frame; scenario: a scenario file's path or a dict of its keys. Keywords as "
      "`scantour plan`'s flags (docs/python.md). Returns a Plan; raises ValueError for bad "
      "input, OSError when a file cannot be read, RuntimeError otherwise.");
  m.def("scenario_yaml", &sp::scenario_yaml, sp::py::arg("scenario"), sp::py::kw_only(),
        sp::py::arg("cloud") = sp::py::none(), sp::py::arg("pois") = sp::py::none(),
        "The scenario (a path or a dict) checked and completed as plan() completes it (POIs "
        "from a file, 2-D POIs' heights from the cloud, a LAS scan's CRS), as YAML text.");
  m.def(
      "read_cloud",
      [](const sp::py::object& path) {
        if (!sp::is_path(path)) throw sp::py::type_error("read_cloud: expected a path");
        return sp::read_cloud(sp::to_path(path));
      },
      sp::py::arg("path"),
      "The points of a scan file as the planner reads them: an (N, 3) float64 array (file's "
      "frame), without NaN, infinite and (0, 0, 0) returns.");
}
