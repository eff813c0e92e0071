#include "scantour/synthetic/district.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "scantour/core/random.hpp"

namespace scantour::synthetic {
namespace {

// The scene's fixed dimensions (a description of the district, not tuning knobs).
constexpr double kCarFromKerb = 0.15;     // gap between a kerb and a parked car's side
constexpr double kParkingLane = 2.0;      // kerb to the outer side of a parked car
constexpr double kFreeLane = 6.0;         // carriageway kept free between parking lanes
constexpr double kCornerMargin = 4.0;     // no parking this close to a block's corner
constexpr double kMouthMargin = 2.0;      // nor this close to an alley's mouth
constexpr double kPostFromKerb = 0.4;     // lamp post centre behind the kerb
constexpr double kPostHalf = 0.1;         // pole: 0.2 x 0.2 m
constexpr double kArmLength = 1.6;        // from the pole's centre over the road
constexpr double kPoiCornerMargin = 1.0;  // POIs stay this far from a facade segment's ends
enum Side { kSouth = 0, kNorth = 1, kWest = 2, kEast = 3 };

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double mm(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

Box3d make_box(double x0, double y0, double z0, double x1, double y1, double z1) {
  Box3d b;
  b.min = Vec3d(x0, y0, z0);
  b.max = Vec3d(x1, y1, z1);
  return b;
}

/// A box given along a street (`along` = 0: the street runs along x) by its extent along the
/// street [s0, s1] and across it [c0, c1].
Box3d street_box(int along, double s0, double s1, double c0, double c1, double z0, double z1) {
  return along == 0 ? make_box(s0, c0, z0, s1, c1, z1) : make_box(c0, s0, z0, c1, s1, z1);
}

/// Sidewalk width of a street of width w (facade to facade): 2 m at 12 m, 3 m from 20 m.
double sidewalk_width(double w) {
  return std::clamp(2.0 + (w - 12.0) / 8.0, 2.0, 3.0);
}

bool inside_xy(const Box3d& b, double x, double y) {
  return x >= b.min.x() && x <= b.max.x() && y >= b.min.y() && y <= b.max.y();
}

}  // namespace

Vec3d Wall::at(double u, double z, double out) const {
  return axis == 0 ? Vec3d(plane + normal * out, u, z) : Vec3d(u, plane + normal * out, z);
}

Status DistrictParams::validate() const {
  auto bad = [](const std::string& m) { return Status::Invalid("district: " + m); };
  if (blocks < 1 || blocks > kMaxDistrictBlocks)
    return bad("blocks must be 1 to " + std::to_string(kMaxDistrictBlocks) + " (got " +
               std::to_string(blocks) + ")");
  if (pois < 1 || pois > 20000)
    return bad("pois must be 1 to 20000 (got " + std::to_string(pois) + ")");
  return validate_layout();
}

Status DistrictParams::validate_layout() const {
  auto bad = [](const std::string& m) { return Status::Invalid("district: " + m); };
  if (!(resolution >= 0.1 && resolution <= 2.0))
    return bad("resolution must be within [0.1, 2] m (got " + num(resolution) + ")");
  if (!(street_min >= 10.0 && street_min <= street_max && street_max <= 40.0))
    return bad("street widths need 10 <= min <= max <= 40 m");
  if (!(block_min >= 30.0 && block_min <= block_max && block_max <= 200.0))
    return bad("block edges need 30 <= min <= max <= 200 m");
  if (!(alley_min >= 3.0 && alley_min <= alley_max && alley_max < 8.0))
    return bad("alley widths need 3 <= min <= max < 8 m");
  if (!(alley_fraction >= 0.0 && alley_fraction <= 1.0))
    return bad("alley fraction must be within [0, 1]");
  if (!(lot_min >= 2.0 && lot_min <= lot_max && lot_max <= 200.0))
    return bad("lot lengths need 2 <= min <= max <= 200 m");
  if (!(facade_min >= 3.0 && facade_min <= facade_max && facade_max <= 200.0))
    return bad("facade heights need 3 <= min <= max <= 200 m");
  if (!(kerb_height >= 0.0 && kerb_height < 0.5)) return bad("kerb height must be in [0, 0.5) m");
  if (!(parked_fill >= 0.0 && parked_fill <= 1.0)) return bad("parked fill must be in [0, 1]");
  if (!(lamp_spacing >= 5.0 && std::isfinite(lamp_spacing)))
    return bad("lamp spacing must be >= 5 m");
  if (!(poi_offset > 0.0 && poi_offset < 2.0)) return bad("POI offset must be in (0, 2) m");
  if (!(poi_z_min >= kerb_height && poi_z_min <= poi_z_max && poi_z_max <= facade_min))
    return bad("POI heights need kerb height <= min <= max <= the lowest facade");
  if (!(noise_sigma >= 0.0 && noise_sigma <= 0.1)) return bad("noise sigma must be in [0, 0.1] m");
  return Status::Ok();
}

namespace {

/// make_district's state: the parameters, the one random stream every step draws from in turn
/// (so the steps run in a fixed order), the district as far as it is built, and the blocks'
/// extents and the kerbs with parking that later steps read.
struct DistrictBuilder {
  const DistrictParams& p;
  Rng rng;
  District d;
  std::vector<double> bx0, bx1, by0, by1;           // the blocks' extents along x and y
  double X = 0.0, Y = 0.0;                          // the district's size
  std::vector<std::array<bool, 2>> park_x, park_y;  // per street: its lower, its upper kerb

  double span = 0.0;  // > 0: the layout fills span x span metres (make_district_spanning)

  explicit DistrictBuilder(const DistrictParams& params, double span_m = 0.0)
      : p(params), rng(params.seed), span(span_m) {
    d.params = params;
  }

  /// The street grid: N + 1 streets and N blocks along one axis, from the outer facade at 0.
  /// With a span, the block edges drawn are then scaled by one factor so that the axis ends at
  /// `span` exactly (the streets keep their widths).
  double layout(std::vector<double>& s0, std::vector<double>& s1, std::vector<double>& b0,
                std::vector<double>& b1, std::vector<double>& sw) {
    std::vector<double> widths, lengths;
    for (int s = 0; s <= p.blocks; ++s) {
      widths.push_back(rng.uniform(p.street_min, p.street_max));
      if (s == p.blocks) break;
      lengths.push_back(rng.uniform(p.block_min, p.block_max));
    }
    if (span > 0.0) {
      double streets = 0.0, blocks = 0.0;
      for (double w : widths) streets += w;
      for (double l : lengths) blocks += l;
      const double f = (span - streets) / blocks;
      for (double& l : lengths) l *= f;
    }
    double c = 0.0;
    for (std::size_t s = 0; s < widths.size(); ++s) {
      const double w = widths[s];
      s0.push_back(c);
      s1.push_back(c + w);
      sw.push_back(sidewalk_width(w));
      c += w;
      if (s == lengths.size()) break;
      b0.push_back(c);
      b1.push_back(c + lengths[s]);
      c += lengths[s];
    }
    if (span > 0.0) {  // the last street's far side is the span, not a sum that rounds near it
      s1.back() = span;
      c = span;
    }
    return c;
  }

  void streets() {
    X = layout(d.street_x0, d.street_x1, bx0, bx1, d.sidewalk_x);
    Y = layout(d.street_y0, d.street_y1, by0, by1, d.sidewalk_y);
  }

  void add_alley(Block& b) {
    b.has_alley = true;
    b.alley_axis = static_cast<int>(rng.below(2));
    const double w = rng.uniform(p.alley_min, p.alley_max);
    const int a = b.alley_axis == 0 ? 0 : 1;  // the coordinate the alley splits
    const double lo = b.box.min[a], hi = b.box.max[a];
    const double c = lo + rng.uniform(0.35, 0.65) * (hi - lo);
    b.alley = b.box;
    b.alley.min[a] = c - w / 2;
    b.alley.max[a] = c + w / 2;
    b.alley.max.z() = 0.0;
  }

  /// Blocks and their alleys (at least one block has one).
  void blocks() {
    const int n = p.blocks;
    bool any_alley = false;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Block b;
        b.bx = i;
        b.by = j;
        b.box = make_box(bx0[i], by0[j], 0.0, bx1[i], by1[j], 0.0);
        if (rng.uniform() < p.alley_fraction) {
          add_alley(b);
          any_alley = true;
        }
        d.blocks.push_back(b);
      }
    if (!any_alley) add_alley(d.blocks[rng.below(d.blocks.size())]);
  }

  /// Footprints, one per block or two beside an alley.
  void footprints() {
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
      const Block& b = d.blocks[k];
      Footprint f{static_cast<int>(k), b.box, {false, false, false, false}};
      if (!b.has_alley) {
        d.footprints.push_back(f);
        continue;
      }
      Footprint g = f;
      if (b.alley_axis == 0) {  // north-south alley: a western and an eastern part
        f.box.max.x() = b.alley.min.x();
        f.alley[kEast] = true;
        g.box.min.x() = b.alley.max.x();
        g.alley[kWest] = true;
      } else {  // east-west alley: a southern and a northern part
        f.box.max.y() = b.alley.min.y();
        f.alley[kNorth] = true;
        g.box.min.y() = b.alley.max.y();
        g.alley[kSouth] = true;
      }
      d.footprints.push_back(f);
      d.footprints.push_back(g);
    }
  }

  /// One facade cut into lots of their own height; returns the highest.
  double add_facade(Wall w, int footprint, bool alley) {
    double top = 0.0;
    const double end = w.u1;
    double cur = w.u0;
    while (cur < end - 1e-9) {
      double len = rng.uniform(p.lot_min, p.lot_max);
      if (end - cur - len < p.lot_min) len = end - cur;  // the last lot takes the rest
      Wall lot = w;
      lot.u0 = cur;
      lot.u1 = cur + len;
      lot.z1 = rng.uniform(p.facade_min, p.facade_max);
      top = std::max(top, lot.z1);
      d.facades.push_back({lot, footprint, alley});
      cur += len;
    }
    return top;
  }

  /// Facades: every side of every footprint, then the facades of the blocks around the
  /// district, facing it across the perimeter streets; and the district's extent.
  void facades() {
    const double kerb = p.kerb_height;
    for (std::size_t k = 0; k < d.footprints.size(); ++k) {
      Footprint& f = d.footprints[k];
      const Box3d& b = f.box;
      const Wall sides[4] = {
          {1, b.min.y(), -1, b.min.x(), b.max.x(), 0.0, 0.0},  // south
          {1, b.max.y(), +1, b.min.x(), b.max.x(), 0.0, 0.0},  // north
          {0, b.min.x(), -1, b.min.y(), b.max.y(), 0.0, 0.0},  // west
          {0, b.max.x(), +1, b.min.y(), b.max.y(), 0.0, 0.0},  // east
      };
      double top = 0.0;
      for (int s = 0; s < 4; ++s) {
        Wall w = sides[s];
        w.z0 = f.alley[s] ? 0.0 : kerb;  // sidewalks along streets, none in alleys
        top = std::max(top, add_facade(w, static_cast<int>(k), f.alley[s]));
      }
      f.box.max.z() = top;
    }
    double top = 0.0;
    for (const Facade& f : d.facades) top = std::max(top, f.wall.z1);
    top = std::max(top, add_facade({1, 0.0, +1, 0.0, X, kerb, 0.0}, -1, false));
    top = std::max(top, add_facade({1, Y, -1, 0.0, X, kerb, 0.0}, -1, false));
    top = std::max(top, add_facade({0, 0.0, +1, 0.0, Y, kerb, 0.0}, -1, false));
    top = std::max(top, add_facade({0, X, -1, 0.0, Y, kerb, 0.0}, -1, false));
    d.extent = make_box(0.0, 0.0, 0.0, X, Y, top);
  }

  void kerb_face(int axis, double plane, int normal, double u0, double u1) {
    d.kerbs.push_back({axis, plane, normal, u0, u1, 0.0, p.kerb_height});
  }

  /// The sidewalks of one footprint's street-facing sides (the northern and southern ones take
  /// the corner squares) and their kerbs.
  void footprint_sidewalks(const Footprint& f) {
    const double kerb = p.kerb_height;
    const Block& blk = d.blocks[static_cast<std::size_t>(f.block)];
    const double x0 = f.box.min.x(), x1 = f.box.max.x(), y0 = f.box.min.y(), y1 = f.box.max.y();
    const double sw_w = d.sidewalk_x[blk.bx], sw_e = d.sidewalk_x[blk.bx + 1];
    const double sw_s = d.sidewalk_y[blk.by], sw_n = d.sidewalk_y[blk.by + 1];
    const double xa = x0 - (f.alley[kWest] ? 0.0 : sw_w), xb = x1 + (f.alley[kEast] ? 0.0 : sw_e);
    if (!f.alley[kSouth]) {
      d.sidewalks.push_back(make_box(xa, y0 - sw_s, 0.0, xb, y0, kerb));
      kerb_face(1, y0 - sw_s, -1, xa, xb);
      kerb_face(0, xa, -1, y0 - sw_s, y0);
      kerb_face(0, xb, +1, y0 - sw_s, y0);
    }
    if (!f.alley[kNorth]) {
      d.sidewalks.push_back(make_box(xa, y1, 0.0, xb, y1 + sw_n, kerb));
      kerb_face(1, y1 + sw_n, +1, xa, xb);
      kerb_face(0, xa, -1, y1, y1 + sw_n);
      kerb_face(0, xb, +1, y1, y1 + sw_n);
    }
    for (int side : {kWest, kEast}) {
      if (f.alley[side]) continue;
      const double sw = side == kWest ? sw_w : sw_e;
      const double c0 = side == kWest ? x0 - sw : x1, c1 = side == kWest ? x0 : x1 + sw;
      d.sidewalks.push_back(make_box(c0, y0, 0.0, c1, y1, kerb));
      kerb_face(0, side == kWest ? c0 : c1, side == kWest ? -1 : +1, y0, y1);
      if (f.alley[kSouth]) kerb_face(1, y0, -1, c0, c1);
      if (f.alley[kNorth]) kerb_face(1, y1, +1, c0, c1);
    }
  }

  /// Sidewalks along every street-facing side, and their kerbs: the faces towards the
  /// carriageway or an alley's mouth; then those along the district's outer facades.
  void sidewalks() {
    const double kerb = p.kerb_height;
    for (const Footprint& f : d.footprints) footprint_sidewalks(f);
    const double sx0 = d.sidewalk_x.front(), sxn = d.sidewalk_x.back();
    const double sy0 = d.sidewalk_y.front(), syn = d.sidewalk_y.back();
    d.sidewalks.push_back(make_box(0.0, 0.0, 0.0, X, sy0, kerb));
    kerb_face(1, sy0, +1, sx0, X - sxn);
    d.sidewalks.push_back(make_box(0.0, Y - syn, 0.0, X, Y, kerb));
    kerb_face(1, Y - syn, -1, sx0, X - sxn);
    d.sidewalks.push_back(make_box(0.0, sy0, 0.0, sx0, Y - syn, kerb));
    kerb_face(0, sx0, +1, sy0, Y - syn);
    d.sidewalks.push_back(make_box(X - sxn, sy0, 0.0, X, Y - syn, kerb));
    kerb_face(0, X - sxn, -1, sy0, Y - syn);
  }

  /// Which kerbs of each street have parking: both when 6 m stay free between the cars, one
  /// when only that fits.
  void parking(const std::vector<double>& s0, const std::vector<double>& s1,
               const std::vector<double>& sw, std::vector<std::array<bool, 2>>& out) {
    for (std::size_t s = 0; s < s0.size(); ++s) {
      const double carriageway = s1[s] - s0[s] - 2 * sw[s];
      const bool one_side = rng.uniform() < 0.5;
      if (carriageway >= kFreeLane + 2 * kParkingLane)
        out.push_back({true, true});
      else if (carriageway >= kFreeLane + kParkingLane)
        out.push_back({one_side, !one_side});
      else
        out.push_back({false, false});
    }
  }

  /// Parked cars (where the kerb has parking) and lamp posts along one kerb of a street
  /// (`along` 0: it runs along x; `edge` 0: its lower kerb), segment by segment.
  void kerbside(int along, int street, int edge, const std::vector<double>& seg0,
                const std::vector<double>& seg1) {
    const auto& s0 = along == 0 ? d.street_y0 : d.street_x0;
    const auto& s1 = along == 0 ? d.street_y1 : d.street_x1;
    const auto& sw = along == 0 ? d.sidewalk_y : d.sidewalk_x;
    const bool park =
        (along == 0 ? park_y
                    : park_x)[static_cast<std::size_t>(street)][static_cast<std::size_t>(edge)];
    // The kerb line, and the direction from the kerb into the carriageway.
    const double line = edge == 0 ? s0[street] + sw[street] : s1[street] - sw[street];
    const double into = edge == 0 ? 1.0 : -1.0;
    const int face = (along == 0 ? 1 : 0) * 2 + (edge == 0 ? 0 : 1);
    for (std::size_t k = 0; k < seg0.size(); ++k) {
      const double a = seg0[k], b = seg1[k];
      if (park) parked_cars(along, line, into, face, a, b);
      lamp_posts(along, line, into, a, b);
    }
  }

  void parked_cars(int along, double line, double into, int face, double a, double b) {
    double cur = a + kCornerMargin + rng.uniform(0.0, 2.0);
    while (true) {
      const double len = rng.uniform(4.2, 4.8), wid = rng.uniform(1.75, 1.85);
      const double hgt = rng.uniform(1.4, 1.6);
      if (cur + len > b - kCornerMargin) break;
      if (rng.uniform() < p.parked_fill) {
        const double c0 = line + into * kCarFromKerb, c1 = c0 + into * wid;
        d.cars.push_back(
            {street_box(along, cur, cur + len, std::min(c0, c1), std::max(c0, c1), 0.0, hgt),
             face});
      }
      cur += len + rng.uniform(1.0, 2.5);
    }
  }

  void lamp_posts(int along, double line, double into, double a, double b) {
    for (double cur = a + 2.0 + rng.uniform(0.0, p.lamp_spacing); cur < b - 2.0;
         cur += p.lamp_spacing * rng.uniform(0.9, 1.1)) {
      const double c = line - into * kPostFromKerb, h = rng.uniform(6.0, 8.0);
      d.posts.push_back(
          street_box(along, cur - kPostHalf, cur + kPostHalf, c - kPostHalf, c + kPostHalf, 0, h));
      const double arm_end = c + into * kArmLength, arm_start = c + into * kPostHalf;
      d.posts.push_back(street_box(along, cur - kPostHalf, cur + kPostHalf,
                                   std::min(arm_start, arm_end), std::max(arm_start, arm_end),
                                   h - 0.2, h));
    }
  }

  /// Parked cars and lamp posts along both kerbs of every street, block side by block side,
  /// leaving the alleys' mouths and the corners free.
  void street_furniture() {
    const int n = p.blocks;
    parking(d.street_y0, d.street_y1, d.sidewalk_y, park_y);
    parking(d.street_x0, d.street_x1, d.sidewalk_x, park_x);
    for (int along = 0; along < 2; ++along) {
      const auto& b0 = along == 0 ? bx0 : by0;
      const auto& b1 = along == 0 ? bx1 : by1;
      for (int street = 0; street <= n; ++street)
        for (int edge = 0; edge < 2; ++edge) {
          // The block row (or column) on this side of the street, if any.
          const int row = edge == 0 ? street - 1 : street;
          std::vector<double> seg0, seg1;
          for (int c = 0; c < n; ++c) {
            double a = b0[c], b = b1[c];
            if (row >= 0 && row < n) {
              const Block& blk =
                  d.blocks[static_cast<std::size_t>(along == 0 ? row * n + c : c * n + row)];
              if (blk.has_alley && blk.alley_axis == along) {
                // An alley running across this street's direction opens onto it: two segments.
                const int a_axis = along;  // the coordinate the alley splits
                seg0.push_back(a);
                seg1.push_back(blk.alley.min[a_axis] - kMouthMargin);
                a = blk.alley.max[a_axis] + kMouthMargin;
              }
            }
            seg0.push_back(a);
            seg1.push_back(b);
          }
          kerbside(along, street, edge, seg0, seg1);
        }
    }
  }

  /// POIs: stratified along the total length of the blocks' facades (streets and alleys), at a
  /// random height, poi_offset in front of the facade plane.
  void pois() {
    std::vector<int> candidates;
    std::vector<double> prefix{0.0};
    for (std::size_t k = 0; k < d.facades.size(); ++k) {
      if (d.facades[k].footprint < 0) continue;
      candidates.push_back(static_cast<int>(k));
      prefix.push_back(prefix.back() + d.facades[k].wall.u1 - d.facades[k].wall.u0);
    }
    const double total = prefix.back();
    const int digits = std::max(4, static_cast<int>(std::to_string(p.pois).size()));
    for (int k = 0; k < p.pois; ++k) {
      const double t = (k + rng.uniform()) * total / p.pois;
      const auto it = std::upper_bound(prefix.begin() + 1, prefix.end(), t);
      const std::size_t c = std::min<std::size_t>(static_cast<std::size_t>(it - prefix.begin()) - 1,
                                                  candidates.size() - 1);
      const Wall& w = d.facades[static_cast<std::size_t>(candidates[c])].wall;
      const double m = std::min(kPoiCornerMargin, 0.5 * (w.u1 - w.u0));
      const double u = std::clamp(w.u0 + (t - prefix[c]), w.u0 + m, w.u1 - m);
      const double zlo = std::max(p.poi_z_min, w.z0 + 0.5);
      const double zhi = std::max(zlo, std::min(p.poi_z_max, w.z1 - 0.5));
      const Vec3d q = w.at(u, rng.uniform(zlo, zhi), p.poi_offset);
      std::string id = std::to_string(k + 1);
      id = "P" +
           std::string(static_cast<std::size_t>(digits) -
                           std::min(id.size(), static_cast<std::size_t>(digits)),
                       '0') +
           id;
      d.scenario.pois.push_back({id, Vec3d(mm(q.x()), mm(q.y()), mm(q.z()))});
      d.poi_facade.push_back(candidates[c]);
    }
  }

  /// The scenario: a real car and scanner, the start in the middle of the southern perimeter
  /// street's free lane, facing east.
  void scenario() {
    Scenario& sc = d.scenario;
    sc.name = "district";
    sc.vehicle.length = 4.5;
    sc.vehicle.width = 1.8;
    sc.vehicle.height = 2.1;  // with the scanner head on the roof
    sc.vehicle.min_turning_radius = 5.5;
    sc.vehicle.can_reverse = true;
    sc.sensor.height = 2.0;
    sc.sensor.max_range = 35.0;
    sc.map.resolution = p.resolution;
    const double lo = d.street_y0[0] + d.sidewalk_y[0] + (park_y[0][0] ? kParkingLane : 0.0);
    const double hi = d.street_y1[0] - d.sidewalk_y[0] - (park_y[0][1] ? kParkingLane : 0.0);
    sc.start = {mm(0.5 * (bx0[0] + bx1[0])), mm(0.5 * (lo + hi)), 0.0};
  }
};

}  // namespace

namespace {

Result<District> build_district(const DistrictParams& p, double span) {
  DistrictBuilder b(p, span);
  b.streets();
  b.blocks();
  b.footprints();
  b.facades();
  b.sidewalks();
  b.street_furniture();
  b.pois();
  b.scenario();
  if (auto s = b.d.scenario.validate(); !s.ok()) return s.with_context("district scenario");
  return std::move(b.d);
}

}  // namespace

Result<District> make_district(const DistrictParams& p) {
  if (auto s = p.validate(); !s.ok()) return s;
  return build_district(p, 0.0);
}

int blocks_spanning(const DistrictParams& p, double span) {
  const double street = 0.5 * (p.street_min + p.street_max);
  const double block = 0.5 * (p.block_min + p.block_max);
  return std::max(1, static_cast<int>(std::lround((span - street) / (street + block))));
}

Result<District> make_district_spanning(const DistrictParams& params, double span) {
  if (auto s = params.validate_layout(); !s.ok()) return s;
  if (params.pois < 1) return Status::Invalid("district: pois must be at least 1");
  DistrictParams p = params;
  p.blocks = blocks_spanning(p, span);
  // The streets take at most (blocks + 1) x street_max; the blocks keep at least 30 m each
  // (block_min's own floor) once stretched or shrunk.
  if (!(std::isfinite(span) && span - (p.blocks + 1) * p.street_max >= 30.0 * p.blocks))
    return Status::Invalid("district: a span of " + num(span) + " m holds no street grid");
  return build_district(p, span);
}

std::vector<Vec3f> sample_district(const District& d) {
  const DistrictParams& p = d.params;
  Rng rng(p.seed ^ 0x5a3c0fd15c0ffeeULL);  // a stream of its own, apart from the layout's
  const double s = p.resolution / 2;
  auto noise = [&] {
    if (p.noise_sigma == 0.0) return 0.0;
    double v;
    do {
      v = rng.normal();
    } while (std::abs(v) > 3.0);
    return v * p.noise_sigma;
  };
  std::vector<Vec3f> out;
  {
    double area = d.extent.size().x() * d.extent.size().y();
    for (const Footprint& f : d.footprints) area -= f.box.size().x() * f.box.size().y();
    for (const Facade& f : d.facades) area += (f.wall.u1 - f.wall.u0) * (f.wall.z1 - f.wall.z0);
    out.reserve(static_cast<std::size_t>(std::max(0.0, area) / (s * s) * 1.02));
  }
  // One stratified face: axis-normal plane, extents along u = (axis + 1) % 3 and
  // v = (axis + 2) % 3.
  auto face = [&](int axis, double plane, double u0, double u1, double v0, double v1) {
    const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
    const int nu = std::max(1, static_cast<int>(std::ceil((u1 - u0) / s - 1e-9)));
    const int nv = std::max(1, static_cast<int>(std::ceil((v1 - v0) / s - 1e-9)));
    const double su = (u1 - u0) / nu, sv = (v1 - v0) / nv;
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        Vec3d q;
        q[ua] = u0 + (i + rng.uniform()) * su;
        q[va] = v0 + (j + rng.uniform()) * sv;
        q[axis] = plane + noise();
        out.emplace_back(q.cast<float>());
      }
  };
  auto wall = [&](const Wall& w) {
    if (w.axis == 0)
      face(0, w.plane, w.u0, w.u1, w.z0, w.z1);  // u = y, v = z
    else
      face(1, w.plane, w.z0, w.z1, w.u0, w.u1);  // u = z, v = x
  };
  // A box's faces but the bottom and those in `skip` (face index axis * 2 + max side).
  auto box_faces = [&](const Box3d& b, unsigned skip) {
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        if ((axis == 2 && side == 0) || (skip >> (axis * 2 + side) & 1u)) continue;
        const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
        face(axis, side ? b.max[axis] : b.min[axis], b.min[ua], b.max[ua], b.min[va], b.max[va]);
      }
  };

  // The ground: the streets and the alleys, stratified rectangle by rectangle; a point under a
  // parked car is not seen, one on a sidewalk lies at the kerb's height. Cars and sidewalks are
  // looked up in a bucket grid.
  {
    constexpr double kBucket = 8.0;
    const int bw = static_cast<int>(std::ceil(d.extent.size().x() / kBucket)) + 1;
    const int bh = static_cast<int>(std::ceil(d.extent.size().y() / kBucket)) + 1;
    std::vector<std::vector<int>> buckets(static_cast<std::size_t>(bw) * bh);
    std::vector<const Box3d*> items;
    for (const ParkedCar& c : d.cars) items.push_back(&c.box);
    const std::size_t ncars = items.size();
    for (const Box3d& b : d.sidewalks) items.push_back(&b);
    for (std::size_t k = 0; k < items.size(); ++k) {
      const Box3d& b = *items[k];
      const int i0 = std::max(0, static_cast<int>(b.min.x() / kBucket));
      const int i1 = std::min(bw - 1, static_cast<int>(b.max.x() / kBucket));
      const int j0 = std::max(0, static_cast<int>(b.min.y() / kBucket));
      const int j1 = std::min(bh - 1, static_cast<int>(b.max.y() / kBucket));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          buckets[static_cast<std::size_t>(j) * bw + i].push_back(static_cast<int>(k));
    }
    std::vector<Box3d> rects;
    const int n = p.blocks;
    const double X = d.extent.max.x();
    for (int t = 0; t <= n; ++t)
      rects.push_back(make_box(0.0, d.street_y0[t], 0.0, X, d.street_y1[t], 0.0));
    for (int c = 0; c < n; ++c)
      for (int sx = 0; sx <= n; ++sx)
        rects.push_back(make_box(d.street_x0[sx], d.street_y1[c], 0.0, d.street_x1[sx],
                                 d.street_y0[c + 1], 0.0));
    for (const Block& b : d.blocks)
      if (b.has_alley) rects.push_back(b.alley);
    for (const Box3d& r : rects) {
      const int nx = std::max(1, static_cast<int>(std::ceil(r.size().x() / s - 1e-9)));
      const int ny = std::max(1, static_cast<int>(std::ceil(r.size().y() / s - 1e-9)));
      const double sx = r.size().x() / nx, sy = r.size().y() / ny;
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const double x = r.min.x() + (i + rng.uniform()) * sx;
          const double y = r.min.y() + (j + rng.uniform()) * sy;
          double z = noise();
          const int bi = std::min(bw - 1, static_cast<int>(x / kBucket));
          const int bj = std::min(bh - 1, static_cast<int>(y / kBucket));
          bool under_car = false, on_sidewalk = false;
          for (int k : buckets[static_cast<std::size_t>(bj) * bw + bi]) {
            if (!inside_xy(*items[static_cast<std::size_t>(k)], x, y)) continue;
            (static_cast<std::size_t>(k) < ncars ? under_car : on_sidewalk) = true;
          }
          if (under_car) continue;
          if (on_sidewalk) z += p.kerb_height;
          out.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
        }
    }
  }
  for (const Facade& f : d.facades) wall(f.wall);
  for (const Wall& k : d.kerbs) wall(k);
  for (const ParkedCar& c : d.cars) box_faces(c.box, 1u << c.kerb_face);
  for (const Box3d& b : d.posts) box_faces(b, 0u);
  return out;
}

bool in_footprint(const District& d, double x, double y) {
  for (const Footprint& f : d.footprints)
    if (inside_xy(f.box, x, y)) return true;
  return false;
}

bool inside_solid(const District& d, const Vec3d& q) {
  if (!inside_xy(d.extent, q.x(), q.y())) return true;
  for (const Footprint& f : d.footprints)
    if (f.box.contains(q)) return true;
  for (const ParkedCar& c : d.cars)
    if (c.box.contains(q)) return true;
  for (const Box3d& b : d.posts)
    if (b.contains(q)) return true;
  for (const Box3d& b : d.sidewalks)
    if (b.contains(q)) return true;
  return false;
}

}  // namespace scantour::synthetic
