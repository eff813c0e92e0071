#pragma once
// A synthetic city district for benchmarks and tests at survey scale: a street grid of N x N
// blocks with building facades of varied height, some blocks split by an alley narrower than
// 8 m, raised sidewalks with kerbs, parked cars along the kerbs, lamp posts, and K POIs in front
// of the facades that face a street or an alley. The cloud holds what a mobile scan from the
// streets sees: the street, alley and sidewalk ground, the street-facing facades (the blocks'
// and those of the blocks around the district across the perimeter street), the kerbs and the
// visible faces of cars and posts; no roofs, no backyards, no inner faces, no ground under a car.
//
// Everything is an axis-aligned box or rectangle; the ground is z = 0 (carriageway and alleys)
// and z = kerb_height (sidewalks). The district's south-west corner (the outer facades') is at
// (0, 0). Time and memory: O(points) with points ~ (ground area + facade area) / stratum^2, about
// 13 million for 10 x 10 blocks at a 0.5 m map (0.25 m strata).

#include <cstdint>
#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"

namespace scantour::synthetic {

/// The most blocks along a side. The points (12 bytes each) and the encoded .ply (as many
/// again, 36 bytes with --pcd) are held in memory: 10 x 10 blocks are 14.2 million points and
/// 382 MB at peak; 20 x 20 are 55.8 million points and 2.0 GB with --pcd (measured, 129 s on
/// a loaded 2-core machine); 30 x 30 (the former maximum) about 125 million points and 3.4 to
/// 4.5 GB, past a 4 GB machine (it ran out of memory after 21 s).
inline constexpr int kMaxDistrictBlocks = 20;

/// What to build. Every length in metres. validate() names the first bad field.
struct DistrictParams {
  int blocks = 4;           ///< N: the district has N x N blocks (1 to kMaxDistrictBlocks)
  int pois = 100;           ///< K POIs (1 to 20000)
  std::uint64_t seed = 1;   ///< every random choice (layout, sampling) derives from it
  double resolution = 0.5;  ///< the scenario's map resolution; surfaces are sampled at half of it

  double street_min = 12.0, street_max = 20.0;  ///< street width, facade to facade
  double block_min = 72.0, block_max = 92.0;    ///< block edge
  double alley_min = 6.0, alley_max = 7.0;      ///< alley width (must stay below 8 m)
  double alley_fraction = 0.3;                  ///< share of blocks split by an alley (>= 1 block)
  double lot_min = 10.0, lot_max = 30.0;        ///< facade segments of one height
  double facade_min = 6.0, facade_max = 18.0;   ///< facade heights
  double kerb_height = 0.15;                    ///< sidewalks above the carriageway
  double parked_fill = 0.7;                     ///< share of parking slots holding a car
  double lamp_spacing = 30.0;                   ///< along each sidewalk
  double poi_offset = 0.65;  ///< POIs this far in front of the facade plane (see the .cpp)
  double poi_z_min = 1.0, poi_z_max = 6.0;  ///< POI heights above the carriageway
  double noise_sigma = 0.01;                ///< Gaussian noise along the normal, clipped at 3 sigma

  /// The counts (blocks, pois) and then validate_layout().
  Status validate() const;
  /// Every field but the counts: the dimensions, shares and the resolution.
  Status validate_layout() const;
};

/// A vertical rectangle: the plane axis = `plane` (axis 0: x, 1: y), spanning `u0..u1` along the
/// other horizontal axis and `z0..z1`; `normal` (+1 or -1 along the axis) points to the side it
/// is seen from.
struct Wall {
  int axis = 0;
  double plane = 0.0;
  int normal = 1;
  double u0 = 0.0, u1 = 0.0, z0 = 0.0, z1 = 0.0;
  /// The point at (u, z) moved `out` metres along the normal.
  Vec3d at(double u, double z, double out = 0.0) const;
};

struct Facade {
  Wall wall;
  int footprint = -1;  ///< index into District::footprints; -1: a facade around the district
  bool alley = false;  ///< faces an alley (else a street)
};

/// A building footprint: a whole block, or one part of a block split by an alley.
struct Footprint {
  int block = 0;  ///< index into District::blocks
  Box3d box;      ///< z from 0 to the highest facade around it
  bool alley[4];  ///< side faces the alley, in the order south, north, west, east
};

struct Block {
  int bx = 0, by = 0;  ///< column and row in the grid
  Box3d box;           ///< the whole block (footprints and alley)
  bool has_alley = false;
  int alley_axis = 0;  ///< 0: the alley runs north-south (splits x); 1: east-west
  Box3d alley;         ///< the alley's ground (z = 0)
};

/// A parked car: a box on the carriageway beside a kerb. `kerb_face` is the face towards the kerb
/// (axis * 2 + 1 for the face at the box's maximum along the axis, axis * 2 for its minimum): a
/// scan from the road does not see it.
struct ParkedCar {
  Box3d box;
  int kerb_face = 0;
};

struct District {
  DistrictParams params;
  Box3d extent;  ///< the ground between the outer facades; z from 0 to the highest facade
  std::vector<double> street_x0, street_x1, street_y0, street_y1;  ///< N + 1 streets per axis
  std::vector<double> sidewalk_x, sidewalk_y;  ///< sidewalk width of each street
  std::vector<Block> blocks;                   ///< N x N, row by row from the south-west
  std::vector<Footprint> footprints;
  std::vector<Facade> facades;
  std::vector<Box3d> sidewalks;  ///< z from 0 to kerb_height
  std::vector<Wall> kerbs;       ///< faces of the sidewalks towards the carriageway
  std::vector<ParkedCar> cars;
  std::vector<Box3d> posts;     ///< lamp posts: a pole and an arm over the road, two boxes each
  std::vector<int> poi_facade;  ///< for each scenario POI, the facade it stands in front of
  Scenario scenario;            ///< a real car, 0.5 m map, the start on a street
};

/// Builds the layout and the scenario (no points yet). Deterministic for the parameters.
Result<District> make_district(const DistrictParams& params);

/// The number of blocks per axis that fills `span` metres best with streets and blocks of the
/// mean widths: round((span - street) / (street + block)), at least 1.
int blocks_spanning(const DistrictParams& params, double span);

/// make_district's layout filling exactly span x span metres (the outer facades at 0 and at
/// `span`): blocks_spanning(span) blocks per axis (`params.blocks` is ignored), the block edges
/// drawn as make_district draws them and then scaled, per axis, by the one factor that makes
/// streets and blocks add up to `span` (so an edge may leave [block_min, block_max] by a few
/// per cent). Any number of POIs (at least 1); no upper limit on the counts: the caller bounds
/// the span (the synthetic city, city.hpp). Checks validate_layout(), and that the span holds
/// the grid (blocks of at least 30 m between streets of street_max).
Result<District> make_district_spanning(const DistrictParams& params, double span);

/// Samples every visible surface: one point in each square stratum of edge resolution / 2, moved
/// along the surface normal by clipped Gaussian noise. Same district, same points, bit for bit.
std::vector<Vec3f> sample_district(const District& district);

/// True if p lies inside a building footprint, a car, a post or a sidewalk slab, or outside the
/// extent.
bool inside_solid(const District& district, const Vec3d& p);

/// True if the vertical line through (x, y) meets a footprint (the ground there is not scanned).
bool in_footprint(const District& district, double x, double y);

}  // namespace scantour::synthetic
