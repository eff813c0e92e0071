// The Python module's inputs and errors (python/convert.hpp).

#include "convert.hpp"

#include <Python.h>

#include <cctype>
#include <cmath>
#include <sstream>

#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/scenario_inputs.hpp"

namespace scantour::python {

void raise(const Status& s) {
  PyObject* type = PyExc_RuntimeError;
  switch (s.code()) {
    case StatusCode::kInvalidInput:
    case StatusCode::kUnsupported:
      type = PyExc_ValueError;
      break;
    case StatusCode::kIoError:
      type = PyExc_OSError;
      break;
    case StatusCode::kBudgetSpent:
      type = PyExc_TimeoutError;
      break;
    default:
      break;
  }
  PyErr_SetString(type, s.message().c_str());
  throw py::error_already_set();
}

bool is_path(const py::handle& h) {
  return py::isinstance<py::str>(h) || py::isinstance<py::bytes>(h) || py::hasattr(h, "__fspath__");
}

std::string to_path(const py::handle& h) {
  const py::module_ os = py::module_::import("os");
  return os.attr("fsdecode")(os.attr("fspath")(h)).cast<std::string>();
}

namespace {

std::string type_name(const py::handle& h) {
  return py::str(py::type::handle_of(h).attr("__name__")).cast<std::string>();
}

std::string shape_text(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s << (k ? ", " : "") << a.shape(k);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

}  // namespace

ArrayCloud array_cloud(const py::handle& obj, const std::string& source) {
  if (!py::isinstance<py::array>(obj))
    throw py::type_error("cloud: expected a path or an (N, 3) numpy array of points, not a " +
                         type_name(obj));
  const auto arr = py::reinterpret_borrow<py::array>(obj);
  if (arr.ndim() != 2 || arr.shape(1) != 3)
    throw py::value_error(
        "cloud: an array of points must have the shape (N, 3) (x, y, z a row); "
        "this one has the shape " +
        shape_text(arr));
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::value_error(std::string("cloud: the points must be numbers (a float or integer "
                                      "array), not of the dtype kind '") +
                          kind + "'");
  if (arr.shape(0) == 0) throw py::value_error("cloud: the array holds no points");
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(arr);
  if (!a) throw py::error_already_set();
  ArrayCloud out;
  const auto n = static_cast<std::size_t>(a.shape(0));
  out.xyz.assign(a.data(), a.data() + 3 * n);
  for (std::size_t i = 0; i < 3 * n; ++i)
    if (!std::isfinite(out.xyz[i])) {
      const char* axis[] = {"x", "y", "z"};
      throw py::value_error("cloud: row " + std::to_string(i / 3) + " has " +
                            (std::isnan(out.xyz[i]) ? "a NaN" : "an infinite") + " " + axis[i % 3] +
                            " coordinate: every point of an array must be finite (drop such "
                            "rows first, e.g. cloud[np.isfinite(cloud).all(axis=1)])");
    }
  cloud::RawCloud raw;
  raw.path = source;
  raw.format = cloud::Format::kText;
  raw.encoding = "numpy array";
  raw.xyz = out.xyz;
  raw.fields = {{"x", "float64", 1}, {"y", "float64", 1}, {"z", "float64", 1}};
  auto c = cloud::clean(std::move(raw));
  if (!c.ok()) raise(c.status());
  out.cloud = std::move(c).value();
  return out;
}

py::array_t<double> read_cloud(const std::string& path) {
  Result<cloud::RawCloud> raw = Status::Internal("not read");
  {
    py::gil_scoped_release release;
    raw = cloud::read_raw(path);
  }
  if (!raw.ok()) raise(raw.status());
  const std::vector<double>& xyz = raw->xyz;
  std::vector<double> kept;
  kept.reserve(xyz.size());
  // As cloud::clean's defaults: a coordinate that is not finite, or a return at exactly the
  // origin (a sensor's "no return"), is dropped.
  for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
    const double x = xyz[i], y = xyz[i + 1], z = xyz[i + 2];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    if (x == 0.0 && y == 0.0 && z == 0.0) continue;
    kept.insert(kept.end(), {x, y, z});
  }
  py::array_t<double> out({static_cast<py::ssize_t>(kept.size() / 3), py::ssize_t{3}});
  std::copy(kept.begin(), kept.end(), out.mutable_data());
  return out;
}

namespace {

/// json.dumps's `default`: numpy scalars and arrays as numbers and lists, paths as text.
py::object json_default(const py::handle& o) {
  if (py::hasattr(o, "__fspath__")) return py::str(to_path(o));
  if (py::hasattr(o, "tolist")) return o.attr("tolist")();
  throw py::type_error("scenario: a value of the type " + type_name(o) +
                       " has no YAML form (numbers, text, lists and dicts)");
}

/// parse_scenario's message "NAME:LINE: key: problem" without the line: the line is the one of
/// the dict's JSON text, which the caller never sees.
std::string without_line(const std::string& message, const std::string& name) {
  if (message.rfind(name + ":", 0) != 0) return message;
  std::size_t k = name.size() + 1;
  const std::size_t digits = k;
  while (k < message.size() && std::isdigit(static_cast<unsigned char>(message[k]))) ++k;
  if (k == digits || k >= message.size() || message[k] != ':') return message;
  return name + message.substr(k);
}

}  // namespace

Scenario read_scenario_arg(const py::handle& scenario, const py::handle& pois,
                           const std::string& scan, const std::vector<double>* points) {
  planner::ScenarioInputs in;
  in.scan = scan;
  in.points = points;
  Scenario s;
  if (py::isinstance<py::dict>(scenario)) {
    in.scenario_file = "scenario (dict)";
    const auto d = py::reinterpret_borrow<py::dict>(scenario);
    const std::string text = py::module_::import("json")
                                 .attr("dumps")(d, py::arg("indent") = 1,
                                                py::arg("default") = py::cpp_function(json_default))
                                 .cast<std::string>();
    io::ScenarioPart part;
    part.pois_in_file = true;
    auto parsed = io::parse_scenario(text, in.scenario_file, part);
    if (!parsed.ok())
      raise(Status(parsed.status().code(),
                   without_line(parsed.status().message(), in.scenario_file)));
    s = std::move(parsed).value();
    if (d.contains("pois") && is_path(d["pois"])) in.pois_file = to_path(d["pois"]);
  } else if (is_path(scenario)) {
    in.scenario_file = to_path(scenario);
    auto src = io::read_scenario_source(in.scenario_file);
    if (!src.ok()) raise(src.status());
    s = std::move(src->scenario);
    in.pois_file = src->pois_file;
  } else {
    throw py::type_error(
        "scenario: expected a path to a scenario YAML file or a dict of its keys, not a " +
        type_name(scenario));
  }
  if (!pois.is_none()) {
    if (!is_path(pois)) throw py::type_error("pois: expected a path to a POI file or None");
    in.pois_file = to_path(pois);
  }
  Result<planner::CompletedScenario> done = Status::Internal("not completed");
  {
    py::gil_scoped_release release;  // a POI layer is read, maybe a scan for 2-D POIs' heights
    done = planner::complete_scenario(std::move(s), in);
  }
  if (!done.ok()) raise(done.status());
  for (const std::string& w : done->warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
  return std::move(done->scenario);
}

planner::PlannerOptions planner_options(const PlanArgs& a) {
  auto one_of = [](const std::string& key, const std::string& v, const char* x, const char* y) {
    if (v != x && v != y)
      throw py::value_error(key + ": must be '" + x + "' or '" + y + "', not '" + v + "'");
  };
  one_of("method", a.method, "ours", "paper");
  one_of("cost", a.cost, "length", "time");
  if (a.observe) one_of("observe", *a.observe, "stops", "drive");
  if (a.threads < 1 || a.threads > 64)
    throw py::value_error("threads: must be 1 to 64, not " + std::to_string(a.threads));
  if (a.time_limit && !(*a.time_limit >= 0.01 && *a.time_limit <= 86400.0))
    throw py::value_error("time_limit: must be 0.01 to 86400 s");
  if (a.resolution && !(*a.resolution > 0.0 && std::isfinite(*a.resolution)))
    throw py::value_error("resolution: must be a positive number of metres");
  planner::PlannerOptions po;
  po.method = a.method == "paper" ? planner::Method::kPaper : planner::Method::kOurs;
  po.cost = a.cost == "time" ? planner::CostKind::kTime : planner::CostKind::kLength;
  po.seed = a.seed;
  po.threads = a.threads;
  // As `scantour plan`: the whole plan's budget 3600 s; a limit given also bounds the tour
  // stage, and keeps back the pictures' time (about a microsecond a grid cell).
  po.time_limit = a.time_limit.value_or(3600.0);
  if (a.time_limit) {
    po.tour_seconds = *a.time_limit;
    po.output_seconds_per_cell = 1.2e-6;
  }
  po.smoothing.enabled = a.smooth;
  po.pass_by = a.pass_by;
  if (a.observe) po.observe = *a.observe == "drive" ? ObserveMode::kDrive : ObserveMode::kStops;
  po.resolution = a.resolution;
  if (auto s = po.validate(); !s.ok()) raise(s);
  return po;
}

}  // namespace scantour::python
