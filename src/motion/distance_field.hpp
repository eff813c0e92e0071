#pragma once
// Internal to motion/: a lazily grown 2-D distance field (a Dijkstra from one root cell over the
// passable cells of a NavigabilityGrid, 8- or 16-connected), resumed on demand and stored in
// tiles allocated as the search front reaches them.
//
// Connectivity. 8-connected (the search's heuristic): steps r and r sqrt 2. 16-connected (the
// arc lower bounds, docs/algorithms.md): also the eight long steps (+-1, +-2) and (+-2, +-1) of
// r sqrt 5, each taken only where one of the two cells beside its middle (the cells an 8-connected
// way of a straight and a diagonal step passes through) is passable: a long step is the
// shortcut of such a pair, so the 16-connected field never crosses where the 8-connected one
// cannot, and it reaches the same cells (the same components).
//
// Values. Step costs are the cell size r, r sqrt 2 (and r sqrt 5), summed in float from the root
// outwards (as the full Dijkstra of earlier versions did). A cell's settled value is the least such
// sum over all paths, a fixed point that no order of resumption changes: settled values are exact
// and the same whoever grew the field, how far, in which steps. Readers only ever see settled
// values; tentative ones are kept apart (negated) and never returned.
//
// Queue. Only two (three) step costs exist, so the Dijkstra keeps one FIFO queue per step cost:
// the keys entering each are non-decreasing (a settled key plus a constant), and taking the
// smallest head pops every entry in key order, as a heap would, at O(1) per operation.
//
// Threads. Growing takes the field's mutex. A settled value is written once, atomically, and
// never changes; tiles are published with release and read with acquire. So settled(), and the
// fast path of distance() and truncated(), read without a lock while another thread grows the
// field, and never see a half-written value.
//
// Memory: a tile table of one pointer per 32 x 32 cells, 4 KiB per tile touched (settled or on the
// front), 8 bytes per queued entry; the queues are freed once the component is exhausted.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "scantour/density/navigability.hpp"

namespace scantour::motion::detail {

constexpr int kTileBits = 5;
constexpr int kTile = 1 << kTileBits;

/// A tile of a field: >= 0 settled (+infinity: closed, never reached: off passable ground or
/// beyond the grid); < 0: minus the tentative value (-infinity: not reached yet).
struct Tile {
  alignas(64) float v[kTile * kTile];
  /// Atomic accesses (std::atomic_ref), once the tile is published; it is filled plainly before.
  float load(int o) const {
    return std::atomic_ref<float>(const_cast<float&>(v[o])).load(std::memory_order_relaxed);
  }
  void store(int o, float x) { std::atomic_ref<float>(v[o]).store(x, std::memory_order_relaxed); }
};

/// What every field of one grid shares: the size, the step costs, which cells are passable, and
/// the tiles. Tiles come in slabs of 64 (256 KiB, mapped directly rather than carved from the
/// heap of whichever thread asked) and go back to a free list when their field is dropped, so a
/// new field reuses them instead of asking the kernel for fresh pages. Slabs are kept until the
/// context is destroyed: tile memory is the peak of the tiles live at once (the cache's budget
/// plus the fields in use by running calls).
class FieldContext {
 public:
  explicit FieldContext(const density::NavigabilityGrid& grid);
  ~FieldContext();
  FieldContext(const FieldContext&) = delete;
  FieldContext& operator=(const FieldContext&) = delete;

  const density::NavigabilityGrid* grid;
  int width = 0, height = 0;
  float step = 0.0f, diag = 0.0f, knight = 0.0f;  ///< r, r sqrt 2 and r sqrt 5, in float
  std::vector<std::uint8_t> passable;
  bool is_passable(int i, int j) const {
    return passable[static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
                    static_cast<std::size_t>(i)] != 0;
  }
  /// The components a Dijkstra from (i, j) enters: that of (i, j), or, for a cell off passable
  /// ground, those of its passable neighbours. Writes at most 8 to `out`; returns how many.
  int root_components(int i, int j, int* out) const;
  /// Whether a grid lower bound between cells a and b is finite: a == b; b passable and in a
  /// component a's field enters; or b off passable ground, a passable, and some passable
  /// neighbour of b in a's component. (Both off passable ground and apart: plan() finds no arc.)
  bool connected(int ai, int aj, int bi, int bj) const;
  /// Tile (ti, tj), its cells unreached (passable) or closed (+infinity: not passable, or off
  /// the grid).
  Tile* take_tile(int ti, int tj);
  /// Back to the free list.
  void give_tiles(std::vector<Tile*>& tiles);
  /// Bytes of tiles on the free list, and of all slabs.
  std::size_t pooled_bytes() const;
  std::size_t slab_bytes() const;

 private:
  static constexpr std::size_t kSlab = 64;
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<Tile[]>> slabs_;
  std::vector<Tile*> pool_;
};

class DistanceField {
 public:
  /// The field rooted at cell (i, j) (which need not be passable): the root is settled at 0.
  /// `sixteen`: 16-connected (the long steps too), else 8-connected.
  DistanceField(FieldContext& context, int i, int j, bool sixteen = false);
  ~DistanceField();
  DistanceField(const DistanceField&) = delete;
  DistanceField& operator=(const DistanceField&) = delete;

  int root_i() const { return ri_; }
  int root_j() const { return rj_; }
  bool sixteen() const { return sixteen_; }
  /// Whether the long step from (i, j) by (di, dj) (|di|, |dj| = 1, 2 or 2, 1) may be taken: one
  /// of the two cells beside its middle is passable (the cells at either end are the caller's).
  static bool long_step_open(const FieldContext& map, int i, int j, int di, int dj) {
    if (di == 2 || di == -2)
      return map.is_passable(i + di / 2, j) || map.is_passable(i + di / 2, j + dj);
    return map.is_passable(i, j + dj / 2) || map.is_passable(i + di, j + dj / 2);
  }
  /// Whether the Dijkstra ever settles (i, j): the root, or a passable cell in a component the
  /// root touches (its own, or, for a root off passable ground, those of its passable
  /// neighbours). Known at once from the grid's components.
  bool reachable(int i, int j) const;
  /// The settled value of (i, j) (+infinity for a cell off passable ground whose tile exists), or
  /// a negative number when it is not settled (yet). Lock-free.
  float settled(int i, int j) const {
    const Tile* t =
        table_[static_cast<std::size_t>((j >> kTileBits) * tiles_x_ + (i >> kTileBits))].load(
            std::memory_order_acquire);
    if (!t) return -1.0f;
    const float v = t->load(offset(i, j));
    return v >= 0.0f ? v : -1.0f;
  }
  /// The exact distance (m) from the root to (i, j); infinity when not reachable. Grows the
  /// field until (i, j) is settled.
  float distance(int i, int j);
  /// min(distance(i, j), limit), infinity when not reachable; grows the field at most until
  /// every cell within `limit` is settled. The same number however far the field was grown.
  double truncated(int i, int j, double limit);
  /// Settles every cell whose distance is at most `limit`.
  void grow_to(double limit);

  /// Bytes held now (tile table, tiles, queues).
  std::size_t bytes() const { return bytes_.load(std::memory_order_relaxed); }
  std::size_t settled_cells() const { return settled_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    float d;
    std::int32_t i, j;
  };
  /// A FIFO ring of entries (power-of-two capacity, doubled when full).
  struct Queue {
    std::unique_ptr<Entry[]> ring;
    std::size_t mask = 0;            ///< capacity - 1 (0 with no storage)
    std::size_t head = 0, tail = 0;  ///< counters; slots are taken modulo the capacity
    std::size_t capacity() const { return ring ? mask + 1 : 0; }
    bool empty() const { return head == tail; }
    const Entry& front() const { return ring[head & mask]; }
    void pop() { ++head; }
    void push(const Entry& e) {
      if (tail - head == capacity()) enlarge();
      ring[tail++ & mask] = e;
    }
    /// The entry `ahead` places behind the front, if there is one.
    const Entry* peek(std::size_t ahead) const {
      return head + ahead < tail ? &ring[(head + ahead) & mask] : nullptr;
    }
    /// At least n free slots.
    void make_room(std::size_t n) {
      if (capacity() - (tail - head) < n) enlarge();
    }
    void enlarge();
    void release() {
      ring.reset();
      mask = head = tail = 0;
    }
  };
  static int offset(int i, int j) { return ((j & (kTile - 1)) << kTileBits) | (i & (kTile - 1)); }
  Tile* tile_for_write(int i, int j);
  /// Under mutex_: pops and settles until (ti, tj) is settled (ti < 0: no target), the smallest
  /// key exceeds `limit`, or the queues are empty.
  void grow(int ti, int tj, double limit);
  void expand(Tile* tile, int i, int j, float d);
  /// The long steps of a 16-connected field.
  void expand_long(int i, int j, float d);
  void prefetch(const Entry* e) const;
  void update_bytes();

  FieldContext* map_;
  int ri_, rj_;
  int root_comps_[8];
  int num_root_comps_ = 0;
  int tiles_x_, tiles_y_;
  std::unique_ptr<std::atomic<Tile*>[]> table_;
  std::vector<Tile*> owned_;
  Queue queues_[3];  ///< [0]: straight steps, [1]: diagonal steps, [2]: long steps
  bool sixteen_ = false;
  bool exhausted_ = false;
  std::mutex mutex_;
  std::atomic<std::size_t> bytes_{0};
  std::atomic<std::size_t> settled_{0};
};

}  // namespace scantour::motion::detail
