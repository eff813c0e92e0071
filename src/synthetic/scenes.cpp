#include "scantour/synthetic/scenes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scantour/core/random.hpp"

namespace scantour::synthetic {
namespace {

Box3d box(double x0, double y0, double x1, double y1, double height) {
  Box3d b;
  b.min = Vec3d(x0, y0, 0.0);
  b.max = Vec3d(x1, y1, height);
  return b;
}

/// Four outer walls of thickness t around [x0,x1] x [y0,y1], corners included.
void add_outer_walls(Scene& s, double t, double h) {
  const Box3d& in = s.interior;
  const double x0 = in.min.x(), x1 = in.max.x(), y0 = in.min.y(), y1 = in.max.y();
  s.solids.push_back({SolidKind::kOuterWall, "south wall", box(x0 - t, y0 - t, x1 + t, y0, h)});
  s.solids.push_back({SolidKind::kOuterWall, "north wall", box(x0 - t, y1, x1 + t, y1 + t, h)});
  s.solids.push_back({SolidKind::kOuterWall, "west wall", box(x0 - t, y0, x0, y1, h)});
  s.solids.push_back({SolidKind::kOuterWall, "east wall", box(x1, y0, x1 + t, y1, h)});
}

Poi poi(const std::string& id, double x, double y, double z) {
  return {id, Vec3d(x, y, z)};
}

bool strictly_inside(const Box3d& b, const Vec3d& p, double eps) {
  return (p.array() > b.min.array() + eps).all() && (p.array() < b.max.array() - eps).all();
}

}  // namespace

const char* to_string(SolidKind k) {
  switch (k) {
    case SolidKind::kOuterWall:
      return "outer wall";
    case SolidKind::kInnerWall:
      return "inner wall";
    case SolidKind::kObstacle:
      return "obstacle";
  }
  return "?";
}

Scene cross_room() {
  Scene s;
  s.name = "cross-room";
  s.description =
      "Gehrung et al. scene A: a closed 16 x 18 m room with two 10 m walls crossing like a '+', "
      "a POI in each inner corner of the cross (no POI sees another) and the start behind a 4 m "
      "screen that hides every POI.";
  constexpr double kWallHeight = 2.0;
  constexpr double kT = 0.2;  // wall thickness
  s.interior = box(-8.0, -10.0, 8.0, 8.0, kWallHeight);
  add_outer_walls(s, kT, kWallHeight);
  s.solids.push_back(
      {SolidKind::kInnerWall, "cross arm west-east", box(-5.0, -0.1, 5.0, 0.1, kWallHeight)});
  s.solids.push_back(
      {SolidKind::kInnerWall, "cross arm south-north", box(-0.1, -5.0, 0.1, 5.0, kWallHeight)});
  s.solids.push_back(
      {SolidKind::kObstacle, "start screen", box(-2.0, -7.1, 2.0, -6.9, kWallHeight)});
  Scenario& sc = s.scenario;
  sc.name = s.name;
  sc.start = {0.0, -8.5, 0.0};
  sc.sensor.height = 1.2;
  sc.sensor.max_range = 3.5;  // "the vehicle must be close to the POI to measure it"
  sc.map.resolution = 0.1;
  sc.pois = {poi("A1", 1.0, 1.0, 0.8), poi("A2", -1.0, 1.0, 0.8), poi("A3", -1.0, -1.0, 0.8),
             poi("A4", 1.0, -1.0, 0.8)};
  s.sampling = {0.05, 0.1, 0.005};
  s.seed = 20240101;
  return s;
}

Scene nine_rooms() {
  Scene s;
  s.name = "nine-rooms";
  s.description =
      "Gehrung et al. scene B: a 45 x 45 m room cut into 3 x 3 sections of 15 m by four walls "
      "that stop 3 m short of the outer walls; a POI in the centre of every outer section; a "
      "screen in the northern section hides its POI from the two northern gaps, so only the "
      "gaps along the southern, western and eastern walls see two POIs at once.";
  constexpr double kWallHeight = 2.0;
  constexpr double kT = 0.2;
  s.interior = box(0.0, 0.0, 45.0, 45.0, kWallHeight);
  add_outer_walls(s, kT, kWallHeight);
  s.solids.push_back({SolidKind::kInnerWall, "wall x=15", box(14.9, 3.0, 15.1, 42.0, kWallHeight)});
  s.solids.push_back({SolidKind::kInnerWall, "wall x=30", box(29.9, 3.0, 30.1, 42.0, kWallHeight)});
  s.solids.push_back({SolidKind::kInnerWall, "wall y=15", box(3.0, 14.9, 42.0, 15.1, kWallHeight)});
  s.solids.push_back({SolidKind::kInnerWall, "wall y=30", box(3.0, 29.9, 42.0, 30.1, kWallHeight)});
  s.solids.push_back(
      {SolidKind::kObstacle, "north screen", box(17.0, 40.0, 28.0, 40.2, kWallHeight)});
  Scenario& sc = s.scenario;
  sc.name = s.name;
  sc.start = {22.5, 3.0, 0.0};
  sc.sensor.height = 1.2;
  sc.sensor.max_range = 12.0;
  sc.map.resolution = 0.2;  // the cloud is sampled for 0.2 m voxels (files stay under 2 MiB)
  sc.pois = {poi("SW", 7.5, 7.5, 0.8),  poi("S", 22.5, 7.5, 0.8),   poi("SE", 37.5, 7.5, 0.8),
             poi("E", 37.5, 22.5, 0.8), poi("NE", 37.5, 37.5, 0.8), poi("N", 22.5, 37.5, 0.8),
             poi("NW", 7.5, 37.5, 0.8), poi("W", 7.5, 22.5, 0.8)};
  s.sampling = {0.1, 0.2, 0.005};
  s.seed = 20240202;
  return s;
}

std::vector<std::string> scene_names() {
  return {"cross-room", "nine-rooms"};
}

Result<Scene> scene_by_name(const std::string& name) {
  if (name == "cross-room" || name == "A") return cross_room();
  if (name == "nine-rooms" || name == "B") return nine_rooms();
  return Status::Invalid("unknown scene '" + name + "' (known: cross-room, nine-rooms)");
}

bool inside_solid(const Scene& scene, const Vec3d& p) {
  if (p.x() < scene.interior.min.x() || p.x() > scene.interior.max.x() ||
      p.y() < scene.interior.min.y() || p.y() > scene.interior.max.y())
    return true;
  for (const Solid& s : scene.solids)
    if (s.box.contains(p)) return true;
  return false;
}

bool segment_blocked_marched(const Scene& scene, const Vec3d& a, const Vec3d& b, double step) {
  const double len = (b - a).norm();
  const int n = static_cast<int>(std::ceil(len / step));
  for (int i = 1; i < n; ++i) {
    const Vec3d p = a + (b - a) * (static_cast<double>(i) / n);
    for (const Solid& s : scene.solids)
      if (s.box.contains(p)) return true;
  }
  return false;
}

bool segment_blocked(const Scene& scene, const Vec3d& a, const Vec3d& b) {
  const Vec3d d = b - a;
  for (const Solid& s : scene.solids) {
    double t0 = 0.0, t1 = 1.0;
    bool hit = true;
    for (int k = 0; k < 3 && hit; ++k) {
      if (std::abs(d[k]) < 1e-15) {
        if (a[k] < s.box.min[k] || a[k] > s.box.max[k]) hit = false;
        continue;
      }
      double ta = (s.box.min[k] - a[k]) / d[k];
      double tb = (s.box.max[k] - a[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) hit = false;
    }
    if (hit) return true;
  }
  return false;
}

std::vector<Vec3f> sample_surfaces(const Scene& scene) {
  Rng rng(scene.seed);
  const SamplingParams& sp = scene.sampling;
  std::vector<Vec3f> out;
  auto noise = [&] {
    double n;
    do {
      n = rng.normal();
    } while (std::abs(n) > 3.0);
    return n * sp.noise_sigma;
  };
  constexpr double kEps = 1e-9;
  const Box3d& in = scene.interior;
  auto in_room = [&](const Vec3d& p) {
    return p.x() >= in.min.x() - kEps && p.x() <= in.max.x() + kEps && p.y() >= in.min.y() - kEps &&
           p.y() <= in.max.y() + kEps;
  };
  auto covered = [&](const Vec3d& p, std::size_t self) {
    for (std::size_t j = 0; j < scene.solids.size(); ++j)
      if (j != self && strictly_inside(scene.solids[j].box, p, -kEps)) return true;
    return false;
  };
  // Floor: stratified over the interior, skipping the footprints of solids.
  {
    const int nx = static_cast<int>(std::ceil(in.size().x() / sp.floor_spacing));
    const int ny = static_cast<int>(std::ceil(in.size().y() / sp.floor_spacing));
    const double sx = in.size().x() / nx, sy = in.size().y() / ny;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const Vec3d p(in.min.x() + (i + rng.uniform()) * sx, in.min.y() + (j + rng.uniform()) * sy,
                      0.0);
        const double dz = noise();
        bool under = false;
        for (const Solid& s : scene.solids)
          under = under || (p.x() >= s.box.min.x() && p.x() <= s.box.max.x() &&
                            p.y() >= s.box.min.y() && p.y() <= s.box.max.y());
        if (!under) out.emplace_back(Vec3d(p.x(), p.y(), dz).cast<float>());
      }
    }
  }
  // Every face of every solid but its bottom, where it faces the room.
  for (std::size_t k = 0; k < scene.solids.size(); ++k) {
    const Box3d& b = scene.solids[k].box;
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        if (axis == 2 && side == 0) continue;  // bottom face stands on the floor
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const double lu = b.max[u] - b.min[u], lv = b.max[v] - b.min[v];
        const int nu = std::max(1, static_cast<int>(std::ceil(lu / sp.wall_spacing)));
        const int nv = std::max(1, static_cast<int>(std::ceil(lv / sp.wall_spacing)));
        const double plane = side ? b.max[axis] : b.min[axis];
        const double sign = side ? 1.0 : -1.0;
        for (int j = 0; j < nv; ++j) {
          for (int i = 0; i < nu; ++i) {
            Vec3d p;
            p[axis] = plane;
            p[u] = b.min[u] + (i + rng.uniform()) * lu / nu;
            p[v] = b.min[v] + (j + rng.uniform()) * lv / nv;
            const double dn = noise();
            if (!in_room(p) || covered(p, k)) continue;
            // Outer faces of the outer walls lie outside the room: a scan from inside never
            // sees them.
            Vec3d probe = p;
            probe[axis] += sign * 1e-6;
            if (!in_room(probe)) continue;
            p[axis] += sign * dn;
            out.emplace_back(p.cast<float>());
          }
        }
      }
    }
  }
  return out;
}

}  // namespace scantour::synthetic
