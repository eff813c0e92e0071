// A map picture's drawing as files (io/drawing_file.hpp): the JSON of the overlays and a grey
// PNG of the cells.

#include "scantour/io/drawing_file.hpp"

#include <cairo.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>

#include "cairo_png.hpp"
#include "scantour/core/input_file.hpp"
#include "scantour/core/text.hpp"

namespace scantour::io {
namespace {

using json = nlohmann::json;
using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;

constexpr const char* kFormat = "scantour-drawing/1";
/// A cell's grey: (class + 4 x reachable) x kGreyStep (class 0 to 3, reachable 0 to 2).
constexpr int kGreyStep = 20;

double mm(double v) {
  return std::isfinite(v) ? std::round(v * 1000.0) / 1000.0 : v;
}
json xy(const Vec2d& p) {
  return json::array({mm(p.x()), mm(p.y())});
}
json line(const std::pair<Vec2d, Vec2d>& l) {
  return json::array({mm(l.first.x()), mm(l.first.y()), mm(l.second.x()), mm(l.second.y())});
}

json overlays(const MapDrawing& d) {
  json j;
  j["title"] = d.title;
  j["subtitle"] = d.subtitle;
  j["plan"] = d.plan;
  j["legend"] = d.legend;
  j["pixels_per_metre"] = d.pixels_per_metre;
  j["view"] = d.view ? json::array({mm(d.view->min.x()), mm(d.view->min.y()), mm(d.view->max.x()),
                                    mm(d.view->max.y())})
                     : json(nullptr);
  j["start"] =
      d.start ? json::array({mm(d.start->x), mm(d.start->y), mm(d.start->yaw)}) : json(nullptr);
  j["goal"] = d.goal ? xy(*d.goal) : json(nullptr);
  j["goal_yaw"] = d.goal_yaw ? json(mm(*d.goal_yaw)) : json(nullptr);
  json pois = json::array();
  for (const auto& p : d.pois)
    pois.push_back({{"xy", xy(p.position)},
                    {"id", p.id},
                    {"observed", p.observed},
                    {"seen_driving", p.seen_driving},
                    {"planned", p.planned}});
  j["pois"] = pois;
  json views = json::array();
  for (const auto& v : d.views)
    views.push_back({{"xy", xy(v.position)},
                     {"direct", v.direct},
                     {"sees", v.sees},
                     {"at_stop", v.at_stop},
                     {"faint", v.faint}});
  j["views"] = views;
  json drive = json::array();
  for (const auto& p : d.drive) drive.push_back({mm(p.x), mm(p.y), mm(p.yaw), p.reverse ? 1 : 0});
  j["drive"] = drive;
  json stops = json::array(), marks = json::array(), sight = json::array(), grid = json::array();
  for (const auto& p : d.stops) stops.push_back(xy(p));
  for (const auto& p : d.marks) marks.push_back(xy(p));
  for (const auto& l : d.sight_lines) sight.push_back(line(l));
  for (const auto& l : d.grid_lines) grid.push_back(line(l));
  j["stops"] = stops;
  j["marks"] = marks;
  j["marks_label"] = d.marks_label;
  j["sight_lines"] = sight;
  j["grid_lines"] = grid;
  j["grid_label"] = d.grid_label;
  json notes = json::array();
  for (const auto& [at, text] : d.notes) notes.push_back({mm(at.x()), mm(at.y()), text});
  j["notes"] = notes;
  j["legend_area"] = d.legend_area
                         ? json::array({mm(d.legend_area->min.x()), mm(d.legend_area->min.y()),
                                        mm(d.legend_area->max.x()), mm(d.legend_area->max.y())})
                         : json(nullptr);
  return j;
}

struct PngReader {
  std::string_view bytes;
  std::size_t pos = 0;
};

cairo_status_t read_chunk(void* closure, unsigned char* data, unsigned int length) {
  auto* r = static_cast<PngReader*>(closure);
  if (r->pos + length > r->bytes.size()) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(data, r->bytes.data() + r->pos, length);
  r->pos += length;
  return CAIRO_STATUS_SUCCESS;
}

/// The cells and reachability from the grey PNG (top row: the grid's northern row).
Status read_cells(std::string_view png, const std::string& what, MapDrawing& d) {
  PngReader r{png};
  SurfacePtr s(cairo_image_surface_create_from_png_stream(&read_chunk, &r), &cairo_surface_destroy);
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS)
    return Status::Invalid(what + ": the cells file is not a PNG cairo can read");
  const GridGeometry& g = d.geo;
  if (cairo_image_surface_get_width(s.get()) != g.width ||
      cairo_image_surface_get_height(s.get()) != g.height)
    return Status::Invalid(what + ": the cells picture is not width x height of `geometry`");
  cairo_surface_flush(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  const unsigned char* data = cairo_image_surface_get_data(s.get());
  const bool a8 = cairo_image_surface_get_format(s.get()) == CAIRO_FORMAT_A8;
  d.cells.assign(g.size(), CellClass::kUnknown);
  d.reachable.assign(g.size(), 0);
  bool any_reach = false;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const unsigned char* row = data + static_cast<std::ptrdiff_t>(y) * stride;
      const int v =
          a8 ? row[x] : static_cast<int>(reinterpret_cast<const std::uint32_t*>(row)[x] & 0xff);
      const int code = v / kGreyStep;
      if (v % kGreyStep != 0 || code > 11)
        return Status::Invalid(what + ": the cells picture holds a grey (" + std::to_string(v) +
                               ") that is no cell's");
      const std::size_t k = g.index(x, g.height - 1 - y);
      d.cells[k] = static_cast<CellClass>(code % 4);
      d.reachable[k] = static_cast<std::uint8_t>(code / 4);
      any_reach = any_reach || code >= 4;
    }
  if (!any_reach) d.reachable.clear();
  return Status::Ok();
}

Vec2d get_xy(const json& a) {
  return {a.at(0).get<double>(), a.at(1).get<double>()};
}
std::pair<Vec2d, Vec2d> get_line(const json& a) {
  return {Vec2d(a.at(0).get<double>(), a.at(1).get<double>()),
          Vec2d(a.at(2).get<double>(), a.at(3).get<double>())};
}

/// Everything but the cells, from the JSON (throws nlohmann's errors, named by the caller).
void read_overlays(const json& j, MapDrawing& d, std::string& field) {
  field = "title";
  d.title = j.at("title").get<std::string>();
  d.subtitle = j.at("subtitle").get<std::string>();
  field = "plan";
  d.plan = j.at("plan").get<bool>();
  d.legend = j.at("legend").get<bool>();
  d.pixels_per_metre = j.at("pixels_per_metre").get<double>();
  field = "view";
  if (!j.at("view").is_null()) {
    const auto& v = j.at("view");
    d.view = Rect{get_xy(v), {v.at(2).get<double>(), v.at(3).get<double>()}};
  }
  field = "start";
  if (!j.at("start").is_null()) {
    const auto& s = j.at("start");
    d.start = Pose2{s.at(0).get<double>(), s.at(1).get<double>(), s.at(2).get<double>()};
  }
  field = "goal";
  if (!j.at("goal").is_null()) d.goal = get_xy(j.at("goal"));
  if (!j.at("goal_yaw").is_null()) d.goal_yaw = j.at("goal_yaw").get<double>();
  field = "pois";
  for (const auto& p : j.at("pois"))
    d.pois.push_back({get_xy(p.at("xy")), p.at("id").get<std::string>(),
                      p.at("observed").get<bool>(), p.at("seen_driving").get<bool>(),
                      p.at("planned").get<bool>()});
  field = "views";
  for (const auto& v : j.at("views")) {
    MapDrawing::View w{get_xy(v.at("xy")), v.at("direct").get<bool>(),
                       v.at("sees").get<std::vector<int>>(), v.at("at_stop").get<bool>(),
                       v.at("faint").get<bool>()};
    for (int s : w.sees)
      if (s < 0 || static_cast<std::size_t>(s) >= d.pois.size())
        throw std::out_of_range("a view sees POI " + std::to_string(s) + ", not one of the " +
                                std::to_string(d.pois.size()));
    d.views.push_back(std::move(w));
  }
  field = "drive";
  for (const auto& p : j.at("drive"))
    d.drive.push_back({p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>(),
                       p.at(3).get<int>() != 0});
  field = "stops";
  for (const auto& p : j.at("stops")) d.stops.push_back(get_xy(p));
  field = "marks";
  for (const auto& p : j.at("marks")) d.marks.push_back(get_xy(p));
  d.marks_label = j.at("marks_label").get<std::string>();
  field = "sight_lines";
  for (const auto& l : j.at("sight_lines")) d.sight_lines.push_back(get_line(l));
  field = "grid_lines";
  for (const auto& l : j.at("grid_lines")) d.grid_lines.push_back(get_line(l));
  d.grid_label = j.at("grid_label").get<std::string>();
  field = "notes";  // (optional)
  if (j.contains("notes"))
    for (const auto& n : j.at("notes")) d.notes.emplace_back(get_xy(n), n.at(2).get<std::string>());
  field = "legend_area";
  if (j.contains("legend_area") && !j.at("legend_area").is_null()) {
    const auto& v = j.at("legend_area");
    d.legend_area = Rect{get_xy(v), {v.at(2).get<double>(), v.at(3).get<double>()}};
  }
}

}  // namespace

Result<DrawingFiles> encode_drawing(const MapDrawing& d, const std::string& cells_name) {
  const GridGeometry& g = d.geo;
  if (g.width <= 0 || g.height <= 0 || d.cells.size() != g.size() ||
      (!d.reachable.empty() && d.reachable.size() != g.size()))
    return Status::Invalid("drawing: the grid is empty or does not match its cells");
  SurfacePtr s(cairo_image_surface_create(CAIRO_FORMAT_A8, g.width, g.height),
               &cairo_surface_destroy);
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS)
    return Status::Internal("cairo could not create the cells picture");
  cairo_surface_flush(s.get());
  unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const std::size_t k = g.index(x, g.height - 1 - y);
      const int reach = d.reachable.empty() ? 0 : std::min<int>(d.reachable[k], 2);
      data[static_cast<std::ptrdiff_t>(y) * stride + x] =
          static_cast<unsigned char>((static_cast<int>(d.cells[k]) + 4 * reach) * kGreyStep);
    }
  cairo_surface_mark_dirty(s.get());
  auto png = detail::encode_png(s.get());
  if (!png.ok()) return png.status();
  json j;
  j["format"] = kFormat;
  j["cells"] = cells_name;
  j["geometry"] = {{"x0", g.x0},
                   {"y0", g.y0},
                   {"resolution", g.resolution},
                   {"width", g.width},
                   {"height", g.height}};
  const json over = overlays(d);
  for (auto it = over.begin(); it != over.end(); ++it) j[it.key()] = it.value();
  return DrawingFiles{json_text(j, -1) + "\n", std::move(png).value()};
}

Result<MapDrawing> decode_drawing(std::string_view text, std::string_view cells_png,
                                  const std::string& what) {
  MapDrawing d;
  std::string field = "format";
  try {
    const json j = json::parse(text);
    if (j.value("format", "") != kFormat)
      return Status::Invalid(what + ": not a " + std::string(kFormat) + " file");
    field = "geometry";
    const auto& g = j.at("geometry");
    d.geo = GridGeometry{g.at("x0").get<double>(), g.at("y0").get<double>(),
                         g.at("resolution").get<double>(), g.at("width").get<int>(),
                         g.at("height").get<int>()};
    if (d.geo.width <= 0 || d.geo.height <= 0 || !(d.geo.resolution > 0.0))
      return Status::Invalid(what + ": `geometry` holds no cell");
    read_overlays(j, d, field);
  } catch (const std::exception& e) {
    return Status::Invalid(what + ": `" + field + "`: " + e.what());
  }
  if (auto s = read_cells(cells_png, what, d); !s.ok()) return s;
  return d;
}

Result<MapDrawing> read_drawing(const std::string& json_path) {
  auto text = read_input_file(json_path, "drawing");
  if (!text.ok()) return text.status();
  std::string cells;
  try {
    cells = json::parse(*text).at("cells").get<std::string>();
  } catch (const std::exception& e) {
    return Status::Invalid(json_path + ": `cells`: " + e.what());
  }
  const auto slash = json_path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : json_path.substr(0, slash + 1);
  auto png = read_input_file(dir + cells, "drawing cells");
  if (!png.ok()) return png.status();
  return decode_drawing(*text, *png, json_path);
}

}  // namespace scantour::io
