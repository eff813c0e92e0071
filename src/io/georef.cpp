#include "scantour/io/georef.hpp"

#include <proj.h>

#include <cmath>
#include <cstdlib>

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

PJ_CONTEXT* quiet_context() {
  PJ_CONTEXT* ctx = proj_context_create();
  if (!ctx) return nullptr;
  proj_log_level(ctx, PJ_LOG_NONE);  // errors come back through Status, not stderr
  proj_context_set_enable_network(ctx, 0);
  return ctx;
}

/// The EPSG code of `crs`: its own identifier (of a CRS or of a bound CRS's base), else PROJ's
/// identification against the EPSG database with 90% confidence or more.
std::optional<int> epsg_of(PJ_CONTEXT* ctx, PJ* crs) {
  auto own = [](PJ* c) -> std::optional<int> {
    const char* auth = proj_get_id_auth_name(c, 0);
    const char* code = proj_get_id_code(c, 0);
    if (auth && code && std::string(auth) == "EPSG") return std::atoi(code);
    return std::nullopt;
  };
  if (auto e = own(crs)) return e;
  if (proj_get_type(crs) == PJ_TYPE_BOUND_CRS) {
    if (PJ* base = proj_get_source_crs(ctx, crs)) {
      const auto e = own(base);
      proj_destroy(base);
      if (e) return e;
    }
  }
  int* confidence = nullptr;
  PJ_OBJ_LIST* list = proj_identify(ctx, crs, "EPSG", nullptr, &confidence);
  std::optional<int> best;
  if (list) {
    for (int i = 0; i < proj_list_get_count(list) && !best; ++i) {
      if (confidence[i] < 90) continue;
      if (PJ* m = proj_list_get(ctx, list, i)) {
        best = own(m);
        proj_destroy(m);
      }
    }
    proj_list_destroy(list);
    proj_int_list_destroy(confidence);
  }
  return best;
}

}  // namespace

Result<CrsId> identify_crs(const std::string& text) {
  PJ_CONTEXT* ctx = quiet_context();
  if (!ctx) return Status::Internal("PROJ: cannot create a context");
  PJ* crs = proj_create(ctx, text.c_str());
  if (!crs || !proj_is_crs(crs)) {
    const std::string why = last_error(ctx);
    if (crs) proj_destroy(crs);
    proj_context_destroy(ctx);
    return Status::Invalid("not a coordinate reference system PROJ reads (" + why + ")");
  }
  CrsId id;
  const char* name = proj_get_name(crs);
  id.name = name ? name : "unnamed CRS";
  id.epsg = epsg_of(ctx, crs);
  proj_destroy(crs);
  proj_context_destroy(ctx);
  return id;
}

struct CrsTransform::Impl {
  PJ_CONTEXT* ctx = nullptr;
  PJ* p = nullptr;
  ~Impl() {
    if (p) proj_destroy(p);
    if (ctx) proj_context_destroy(ctx);
  }
};

Result<CrsTransform> CrsTransform::between(const std::string& from, const std::string& to) {
  auto impl = std::make_unique<Impl>();
  impl->ctx = quiet_context();
  if (!impl->ctx) return Status::Internal("PROJ: cannot create a context");
  PJ* p = proj_create_crs_to_crs(impl->ctx, from.c_str(), to.c_str(), nullptr);
  if (!p)
    return Status::Invalid("no transformation between the CRSs (" + last_error(impl->ctx) + ")");
  impl->p = proj_normalize_for_visualization(impl->ctx, p);
  proj_destroy(p);
  if (!impl->p)
    return Status::Invalid("no transformation between the CRSs (" + last_error(impl->ctx) + ")");
  CrsTransform t;
  t.impl_ = std::move(impl);
  return t;
}

CrsTransform::CrsTransform(CrsTransform&&) noexcept = default;
CrsTransform& CrsTransform::operator=(CrsTransform&&) noexcept = default;
CrsTransform::~CrsTransform() = default;

Result<Vec2d> CrsTransform::apply(const Vec2d& p) const {
  if (!p.allFinite()) return Status::Invalid("a non-finite coordinate");
  const PJ_COORD c = proj_trans(impl_->p, PJ_FWD, proj_coord(p.x(), p.y(), 0.0, 0.0));
  if (!std::isfinite(c.xy.x) || !std::isfinite(c.xy.y) || c.xy.x == HUGE_VAL)
    return Status::Invalid("(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                           ") lies outside what the CRSs cover");
  return Vec2d(c.xy.x, c.xy.y);
}

Result<Georeference> Georeference::from_epsg(int epsg) {
  const std::string code = "EPSG:" + std::to_string(epsg);
  if (epsg <= 0) return Status::Invalid(code + ": not an EPSG code");
  auto impl = std::make_unique<Impl>();
  impl->ctx = quiet_context();
  if (!impl->ctx) return Status::Internal("PROJ: cannot create a context");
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
