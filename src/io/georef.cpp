#include "scantour/io/georef.hpp"

#include <proj.h>

#include <cmath>

namespace scantour::io {

struct Georeference::Impl {
  PJ_CONTEXT* ctx = nullptr;
  PJ* to_wgs84 = nullptr;
  ~Impl() {
    if (to_wgs84) proj_destroy(to_wgs84);
    if (ctx) proj_context_destroy(ctx);
  }
};

namespace {

std::string last_error(PJ_CONTEXT* ctx) {
  const char* m = proj_context_errno_string(ctx, proj_context_errno(ctx));
  return m ? m : "unknown PROJ error";
}

}  // namespace

Result<Georeference> Georeference::from_epsg(int epsg) {
  const std::string code = "EPSG:" + std::to_string(epsg);
  if (epsg <= 0) return Status::Invalid(code + ": not an EPSG code");
  auto impl = std::make_unique<Impl>();
  impl->ctx = proj_context_create();
  if (!impl->ctx) return Status::Internal("PROJ: cannot create a context");
  proj_log_level(impl->ctx, PJ_LOG_NONE);  // errors come back through Status, not stderr
  proj_context_set_enable_network(impl->ctx, 0);
  PJ* crs = proj_create(impl->ctx, code.c_str());
  if (!crs)
    return Status::Invalid(code + ": PROJ does not know it (" + last_error(impl->ctx) + ")");
  Georeference g;
  g.epsg_ = epsg;
  const char* name = proj_get_name(crs);
  g.name_ = name ? name : code;
  const PJ_TYPE type = proj_get_type(crs);
  Status bad;
  if (type != PJ_TYPE_PROJECTED_CRS) {
    bad = Status::Invalid(code + " (" + g.name_ +
                          ") is not a projected coordinate system; scantour needs a scan in metres "
                          "(e.g. a UTM zone)");
  } else if (PJ* cs = proj_crs_get_coordinate_system(impl->ctx, crs)) {
    double factor = 1.0;
    const char* unit = nullptr;
    if (proj_cs_get_axis_info(impl->ctx, cs, 0, nullptr, nullptr, nullptr, &factor, &unit, nullptr,
                              nullptr) &&
        std::abs(factor - 1.0) > 1e-12)
      bad = Status::Invalid(code + " (" + g.name_ + ") is in " + (unit ? unit : "?") +
                            ", not metres; scantour needs a scan in metres");
    proj_destroy(cs);
  }
  proj_destroy(crs);
  if (!bad.ok()) return bad;
  PJ* p = proj_create_crs_to_crs(impl->ctx, code.c_str(), "EPSG:4326", nullptr);
  if (!p)
    return Status::Invalid(code + ": no transformation to WGS 84 (" + last_error(impl->ctx) + ")");
  impl->to_wgs84 = proj_normalize_for_visualization(impl->ctx, p);  // longitude, latitude
  proj_destroy(p);
  if (!impl->to_wgs84)
    return Status::Invalid(code + ": no transformation to WGS 84 (" + last_error(impl->ctx) + ")");
  g.impl_ = std::move(impl);
  return g;
}

Georeference::Georeference(Georeference&&) noexcept = default;
Georeference& Georeference::operator=(Georeference&&) noexcept = default;
Georeference::~Georeference() = default;

Result<std::vector<Vec2d>> Georeference::to_lon_lat(const std::vector<Vec2d>& en) const {
  std::vector<Vec2d> out;
  out.reserve(en.size());
  for (const Vec2d& p : en) {
    if (!p.allFinite())
      return Status::Invalid("EPSG:" + std::to_string(epsg_) + ": a non-finite coordinate");
    const PJ_COORD c = proj_trans(impl_->to_wgs84, PJ_FWD, proj_coord(p.x(), p.y(), 0.0, 0.0));
    if (!std::isfinite(c.lp.lam) || !std::isfinite(c.lp.phi) || std::abs(c.lp.phi) > 90.0)
      return Status::Invalid("EPSG:" + std::to_string(epsg_) + ": (" + std::to_string(p.x()) +
                             ", " + std::to_string(p.y()) + ") lies outside what " + name_ +
                             " can transform to WGS 84");
    out.emplace_back(c.xy.x, c.xy.y);
  }
  return out;
}

}  // namespace scantour::io
