// The only translation unit of scantour that includes Embree.

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <tuple>
#include <vector>

#include "scantour/core/radix_sort.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "voxel_dda.hpp"

namespace scantour::visibility {
namespace {

struct ErrorLog {
  std::mutex mutex;
  std::string last;
};

void on_embree_error(void* user, RTCError code, const char* str) {
  auto* log = static_cast<ErrorLog*>(user);
  std::lock_guard<std::mutex> lock(log->mutex);
  log->last = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (str ? str : "");
}

/// Box primitives for the user geometry: min corners, all of edge `res`.
struct Boxes {
  std::vector<float> min;  // x y z per box
  float res = 0.1f;
};

inline bool slab(const float* lo, float res, const float o[3], const float d[3], float t0,
                 float t1) {
  for (int k = 0; k < 3; ++k) {
    const float inv = 1.0f / d[k];  // +-inf for d = 0: the comparisons below still hold
    float ta = (lo[k] - o[k]) * inv, tb = (lo[k] + res - o[k]) * inv;
    if (std::isnan(ta) || std::isnan(tb)) {  // o on a slab plane with d = 0
      if (o[k] < lo[k] || o[k] > lo[k] + res) return false;
      continue;
    }
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

void box_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* b = static_cast<const Boxes*>(args->geometryUserPtr);
  const float* lo = &b->min[3 * static_cast<std::size_t>(args->primID)];
  RTCBounds* out = args->bounds_o;
  out->lower_x = lo[0];
  out->lower_y = lo[1];
  out->lower_z = lo[2];
  out->upper_x = lo[0] + b->res;
  out->upper_y = lo[1] + b->res;
  out->upper_z = lo[2] + b->res;
}

void box_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto* b = static_cast<const Boxes*>(args->geometryUserPtr);
  const float* lo = &b->min[3 * static_cast<std::size_t>(args->primID)];
  RTCRayN* rays = args->ray;
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const float o[3] = {RTCRayN_org_x(rays, n, i), RTCRayN_org_y(rays, n, i),
                        RTCRayN_org_z(rays, n, i)};
    const float d[3] = {RTCRayN_dir_x(rays, n, i), RTCRayN_dir_y(rays, n, i),
                        RTCRayN_dir_z(rays, n, i)};
    if (slab(lo, b->res, o, d, RTCRayN_tnear(rays, n, i), RTCRayN_tfar(rays, n, i)))
      RTCRayN_tfar(rays, n, i) = -std::numeric_limits<float>::infinity();
  }
}

void box_intersect(const RTCIntersectFunctionNArguments* args) {
  // Only occlusion rays are cast; a hit query answers with the entry distance.
  const auto* b = static_cast<const Boxes*>(args->geometryUserPtr);
  const float* lo = &b->min[3 * static_cast<std::size_t>(args->primID)];
  RTCRayHitN* rh = args->rayhit;
  const unsigned n = args->N;
  RTCRayN* rays = RTCRayHitN_RayN(rh, n);
  RTCHitN* hits = RTCRayHitN_HitN(rh, n);
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const float o[3] = {RTCRayN_org_x(rays, n, i), RTCRayN_org_y(rays, n, i),
                        RTCRayN_org_z(rays, n, i)};
    const float d[3] = {RTCRayN_dir_x(rays, n, i), RTCRayN_dir_y(rays, n, i),
                        RTCRayN_dir_z(rays, n, i)};
    if (!slab(lo, b->res, o, d, RTCRayN_tnear(rays, n, i), RTCRayN_tfar(rays, n, i))) continue;
    float tin = RTCRayN_tnear(rays, n, i);
    for (int k = 0; k < 3; ++k) {
      if (d[k] == 0.0f) continue;
      const float ta = (lo[k] - o[k]) / d[k], tb = (lo[k] + b->res - o[k]) / d[k];
      tin = std::max(tin, std::min(ta, tb));
    }
    RTCRayN_tfar(rays, n, i) = tin;
    RTCHitN_primID(hits, n, i) = args->primID;
    RTCHitN_geomID(hits, n, i) = args->geomID;
    RTCHitN_instID(hits, n, i, 0) = args->context->instID[0];
  }
}

/// Voxel faces (bit axis * 2 + side, side 1 towards +) with no occupied neighbour, for sorted
/// packed keys: the neighbours along z are adjacent in the order; along x and y the neighbour's
/// key is the key +- one unit of that field, a target that grows with the key, so one pointer
/// sweeps the array per direction. O(n).
std::vector<std::uint8_t> exposed_faces(const std::vector<std::uint64_t>& occ) {
  const std::size_t n = occ.size();
  std::vector<std::uint8_t> faces(n, 0);
  constexpr std::uint64_t kStep[2] = {std::uint64_t{1} << 42, std::uint64_t{1} << 21};
  for (int axis = 0; axis < 2; ++axis)
    for (int side = 0; side < 2; ++side) {
      std::size_t j = 0;
      for (std::size_t q = 0; q < n; ++q) {
        const std::uint64_t t = side ? occ[q] + kStep[axis] : occ[q] - kStep[axis];
        while (j < n && occ[j] < t) ++j;
        if (j >= n || occ[j] != t) faces[q] |= static_cast<std::uint8_t>(1u << (axis * 2 + side));
      }
    }
  for (std::size_t q = 0; q < n; ++q) {
    if (!(q > 0 && occ[q - 1] + 1 == occ[q])) faces[q] |= 1u << 4;
    if (!(q + 1 < n && occ[q] + 1 == occ[q + 1])) faces[q] |= 1u << 5;
  }
  return faces;
}

/// A rectangle of exposed faces, normal along `axis`, on the `side` face of the voxels whose
/// index along the axis is `plane`, covering voxels [u0, u1) along kRunAxis and [w0, w1) along
/// kStackAxis. Indices are voxel index + 2^15 (OctoMap's key space: 16 bits).
struct Rect {
  int axis = 0, side = 0;
  std::uint32_t plane = 0, u0 = 0, u1 = 0, w0 = 0, w1 = 0;
};
constexpr int kRunAxis[3] = {1, 0, 0};    // runs along y on x faces, along x on y and z faces
constexpr int kStackAxis[3] = {2, 2, 1};  // then equal runs stacked along z, z, y
constexpr std::int32_t kKeyOffset = 32768;
constexpr std::uint64_t kField = (std::uint64_t{1} << 17) - 1;

std::int32_t to_index(std::uint32_t key) {
  return static_cast<std::int32_t>(key) - kKeyOffset;
}

/// The exposed faces of the voxels as rectangles: one per face, or merged (coplanar faces of
/// one direction joined into runs, and runs of equal extent on consecutive rows into
/// rectangles). Time O(n) plus the sorts, memory O(faces).
std::vector<Rect> exposed_rects(const std::vector<std::uint64_t>& occ, bool merge) {
  const std::vector<std::uint8_t> faces = exposed_faces(occ);
  std::vector<Rect> out;
  std::vector<std::uint64_t> keys, scratch;
  std::vector<Rect> runs;
  for (int f = 0; f < 6; ++f) {
    const int axis = f / 2, side = f & 1, ua = kRunAxis[axis], wa = kStackAxis[axis];
    keys.clear();
    for (std::size_t q = 0; q < occ.size(); ++q) {
      if (!(faces[q] & (1u << f))) continue;
      const density::VoxelIndex v = density::unpack(occ[q]);
      const std::uint64_t c[3] = {static_cast<std::uint64_t>(v.x + kKeyOffset),
                                  static_cast<std::uint64_t>(v.y + kKeyOffset),
                                  static_cast<std::uint64_t>(v.z + kKeyOffset)};
      keys.push_back(c[axis] << 34 | c[wa] << 17 | c[ua]);
    }
    if (!merge) {
      for (std::uint64_t k : keys) {
        const auto u = static_cast<std::uint32_t>(k & kField);
        const auto w = static_cast<std::uint32_t>((k >> 17) & kField);
        out.push_back({axis, side, static_cast<std::uint32_t>(k >> 34), u, u + 1, w, w + 1});
      }
      continue;
    }
    radix_sort(keys, 51, scratch);
    runs.clear();
    for (std::size_t a = 0; a < keys.size();) {
      std::size_t b = a + 1;
      while (b < keys.size() && keys[b] == keys[b - 1] + 1) ++b;
      const auto u = static_cast<std::uint32_t>(keys[a] & kField);
      const auto w = static_cast<std::uint32_t>((keys[a] >> 17) & kField);
      runs.push_back({axis, side, static_cast<std::uint32_t>(keys[a] >> 34), u,
                      u + static_cast<std::uint32_t>(b - a), w, w + 1});
      a = b;
    }
    std::sort(runs.begin(), runs.end(), [](const Rect& x, const Rect& y) {
      return std::tie(x.plane, x.u0, x.u1, x.w0) < std::tie(y.plane, y.u0, y.u1, y.w0);
    });
    for (std::size_t a = 0; a < runs.size();) {
      Rect r = runs[a];
      std::size_t b = a + 1;
      for (; b < runs.size() && runs[b].plane == r.plane && runs[b].u0 == r.u0 &&
             runs[b].u1 == r.u1 && runs[b].w0 == r.w1;
           ++b)
        r.w1 = runs[b].w1;
      out.push_back(r);
      a = b;
    }
  }
  return out;
}

class EmbreeOcclusion final : public OcclusionQuery {
 public:
  ~EmbreeOcclusion() override {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
  }

  std::string name() const override {
    return geometry_ == EmbreeGeometry::kExposedQuads ? "embree-quads" : "embree-boxes";
  }

  void occluded(std::span<const Segment> segs, std::span<std::uint8_t> out) const override {
    // Embree wants flush-to-zero and denormals-are-zero in every thread that traces; the
    // thread's own modes come back afterwards, so that the rest of the program (which may meet
    // denormal numbers, such as a POI normal [4.9e-324, 4.9e-324, 0]) computes as before.
    struct FloatModes {
      unsigned flush = _MM_GET_FLUSH_ZERO_MODE(), denormals = _MM_GET_DENORMALS_ZERO_MODE();
      ~FloatModes() {
        _MM_SET_FLUSH_ZERO_MODE(flush);
        _MM_SET_DENORMALS_ZERO_MODE(denormals);
      }
    } const restore;
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const Segment& s = segs[i];
      if (!s.from.allFinite() || !s.to.allFinite()) {
        out[i] = 1;
        continue;
      }
      // A tolerance: Embree up to where no voxel it excuses can lie, then the last stretch
      // voxel by voxel with the voxel march's own walk and rule.
      const float f = detail::untolerated_fraction(s, resolution_);
      const Vec3f mid = f < 1.0f ? Vec3f(s.from + f * (s.to - s.from)) : s.to;
      std::uint8_t hit = f > 0.0f ? trace(s.from, mid, ctx) : 0;
      if (!hit && f < 1.0f)
        hit = detail::first_blocking(Segment{mid, s.to, s.tolerance}, resolution_,
                                     [this](std::int64_t x, std::int64_t y, std::int64_t z) {
                                       return occupied(x, y, z);
                                     })
                  ? 1
                  : 0;
      out[i] = hit;
    }
  }

  static Result<std::unique_ptr<OcclusionQuery>> create(const density::OccupancyMap& map,
                                                        const EmbreeOptions& opt) {
    auto self = std::unique_ptr<EmbreeOcclusion>(new EmbreeOcclusion());
    self->geometry_ = opt.geometry;
    self->res_ = static_cast<float>(map.resolution());
    self->resolution_ = map.resolution();
    const std::string config = "threads=" + std::to_string(std::max(1, opt.build_threads));
    self->device_ = rtcNewDevice(config.c_str());
    if (!self->device_)
      return Status::Internal("Embree could not create a device (error " +
                              std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(self->device_, &on_embree_error, &self->log_);
    self->scene_ = rtcNewScene(self->device_);
    rtcSetSceneBuildQuality(self->scene_, RTC_BUILD_QUALITY_MEDIUM);
    const auto& occ = map.occupied();
    self->occupied_ = occ;
    const float r = self->res_;
    RTCGeometry geom = nullptr;
    if (opt.geometry == EmbreeGeometry::kExposedQuads) {
      const std::vector<Rect> rects = exposed_rects(occ, opt.merge_faces);
      if (rects.empty()) return Status::Invalid("the occupancy map has no exposed voxel face");
      const std::size_t nq = rects.size();
      geom = rtcNewGeometry(self->device_, RTC_GEOMETRY_TYPE_QUAD);
      auto* vtx = static_cast<float*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * nq));
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(unsigned), nq));
      if (!vtx || !idx)
        return Status::Internal("Embree could not allocate buffers: " + self->log_.last);
      // Voxel k spans [float(k) r, float(k) r + r): every corner is computed from the voxel it
      // bounds, exactly as for one quad per face.
      auto lower = [r](std::uint32_t key) { return static_cast<float>(to_index(key)) * r; };
      auto upper = [r](std::uint32_t key) { return static_cast<float>(to_index(key)) * r + r; };
      for (std::size_t k = 0; k < nq; ++k) {
        const Rect& q = rects[k];
        const int axis = q.axis, ua = kRunAxis[axis], wa = kStackAxis[axis];
        const float plane = q.side ? upper(q.plane) : lower(q.plane);
        const float u[2] = {lower(q.u0), upper(q.u1 - 1)}, w[2] = {lower(q.w0), upper(q.w1 - 1)};
        const int cu[4] = {0, 1, 1, 0}, cw[4] = {0, 0, 1, 1};
        for (int c = 0; c < 4; ++c) {
          float* p = vtx + 3 * (4 * k + static_cast<std::size_t>(c));
          p[axis] = plane;
          p[ua] = u[cu[c]];
          p[wa] = w[cw[c]];
          idx[4 * k + static_cast<std::size_t>(c)] = static_cast<unsigned>(4 * k) + c;
        }
      }
      self->num_primitives_ = nq;
    } else {
      self->boxes_.res = r;
      self->boxes_.min.resize(occ.size() * 3);
      for (std::size_t q = 0; q < occ.size(); ++q) {
        const density::VoxelIndex v = density::unpack(occ[q]);
        self->boxes_.min[3 * q] = static_cast<float>(v.x) * r;
        self->boxes_.min[3 * q + 1] = static_cast<float>(v.y) * r;
        self->boxes_.min[3 * q + 2] = static_cast<float>(v.z) * r;
      }
      geom = rtcNewGeometry(self->device_, RTC_GEOMETRY_TYPE_USER);
      rtcSetGeometryUserPrimitiveCount(geom, static_cast<unsigned>(occ.size()));
      rtcSetGeometryUserData(geom, &self->boxes_);
      rtcSetGeometryBoundsFunction(geom, &box_bounds, nullptr);
      rtcSetGeometryIntersectFunction(geom, &box_intersect);
      rtcSetGeometryOccludedFunction(geom, &box_occluded);
      self->num_primitives_ = occ.size();
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(self->scene_, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(self->scene_);
    {
      std::lock_guard<std::mutex> lock(self->log_.mutex);
      if (!self->log_.last.empty())
        return Status::Internal("building the Embree scene failed: " + self->log_.last);
    }
    return std::unique_ptr<OcclusionQuery>(std::move(self));
  }

 private:
  EmbreeOcclusion() = default;

  /// One segment without a tolerance, by Embree (its ends finite).
  std::uint8_t trace(const Vec3f& from, const Vec3f& to, RTCIntersectContext& ctx) const {
    const Vec3f d = to - from;
    if (d.squaredNorm() == 0.0f) return point_in_box(from);
    RTCRay ray;
    ray.org_x = from.x();
    ray.org_y = from.y();
    ray.org_z = from.z();
    ray.dir_x = d.x();
    ray.dir_y = d.y();
    ray.dir_z = d.z();
    ray.tnear = 0.0f;
    ray.tfar = 1.0f;
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene_, &ctx, &ray);
    std::uint8_t hit = ray.tfar < 0.0f;
    // Quads are only the faces: a segment that starts inside a voxel and ends inside it or
    // in a neighbour meets no face; the voxel holding `from` counts by contract. Nor does one
    // that slips into a solid through a crack between two faces (exactly along an edge, where
    // Embree need not be watertight across quads) and ends inside it: the voxel holding `to`
    // is met too.
    if (!hit && geometry_ == EmbreeGeometry::kExposedQuads)
      hit = point_in_box(from) || point_in_box(to);
    return hit;
  }

  bool occupied(std::int64_t x, std::int64_t y, std::int64_t z) const {
    const density::VoxelIndex v{static_cast<std::int32_t>(x), static_cast<std::int32_t>(y),
                                static_cast<std::int32_t>(z)};
    return std::binary_search(occupied_.begin(), occupied_.end(), density::pack(v));
  }

  std::uint8_t point_in_box(const Vec3f& p) const {
    return occupied(static_cast<std::int64_t>(std::floor(p.x() / res_)),
                    static_cast<std::int64_t>(std::floor(p.y() / res_)),
                    static_cast<std::int64_t>(std::floor(p.z() / res_)));
  }

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  EmbreeGeometry geometry_ = EmbreeGeometry::kExposedQuads;
  float res_ = 0.1f;
  double resolution_ = 0.1;  // the map's, for the voxel walk (as the voxel march's)
  Boxes boxes_;
  ErrorLog log_;
  std::vector<std::uint64_t> occupied_;  // a copy: the query may outlive the map
  std::size_t num_primitives_ = 0;
};

}  // namespace

Result<std::unique_ptr<OcclusionQuery>> make_embree_occlusion(const density::OccupancyMap& map,
                                                              const EmbreeOptions& options) {
  if (map.occupied().empty()) return Status::Invalid("the occupancy map holds no occupied voxel");
  if (map.occupied().size() > 0xFFFFFFFFull / 6)
    return Status::Invalid("too many occupied voxels for one Embree scene");
  return EmbreeOcclusion::create(map, options);
}

}  // namespace scantour::visibility
