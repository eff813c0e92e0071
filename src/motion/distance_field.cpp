#include "distance_field.hpp"

#include <algorithm>
#include <cmath>

namespace scantour::motion::detail {

FieldContext::FieldContext(const density::NavigabilityGrid& g) : grid(&g) {
  const GridGeometry& geo = g.geometry();
  width = geo.width;
  height = geo.height;
  step = static_cast<float>(geo.resolution);
  diag = step * std::sqrt(2.0f);
  knight = step * std::sqrt(5.0f);
  passable.assign(geo.size(), 0);
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) passable[geo.index(i, j)] = g.passable(i, j) ? 1 : 0;
}

FieldContext::~FieldContext() = default;

Tile* FieldContext::take_tile(int ti, int tj) {
  Tile* t = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pool_.empty()) {
      slabs_.push_back(std::unique_ptr<Tile[]>(new Tile[kSlab]));  // uninitialised
      for (std::size_t k = kSlab; k-- > 0;) pool_.push_back(&slabs_.back()[k]);
    }
    t = pool_.back();
    pool_.pop_back();
  }
  // Passable cells start unreached (-infinity); the others, and cells beyond the grid's edge,
  // start "settled" at +infinity, so that the search skips them without looking them up. Plain
  // writes: the tile is not published yet.
  const int i0 = ti << kTileBits;
  const int n = std::clamp(width - i0, 0, kTile);
  for (int lj = 0; lj < kTile; ++lj) {
    const int j = (tj << kTileBits) + lj;
    float* row = t->v + (lj << kTileBits);
    if (j >= height) {
      std::fill(row, row + kTile, INFINITY);
      continue;
    }
    const std::uint8_t* p = passable.data() +
                            static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(i0);
    for (int li = 0; li < n; ++li) row[li] = p[li] ? -INFINITY : INFINITY;
    std::fill(row + n, row + kTile, INFINITY);
  }
  return t;
}

int FieldContext::root_components(int i, int j, int* out) const {
  if (is_passable(i, j)) {
    out[0] = grid->component(i, j);
    return 1;
  }
  int n = 0;
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) {
      const int ni = i + di, nj = j + dj;
      if ((!di && !dj) || ni < 0 || nj < 0 || ni >= width || nj >= height || !is_passable(ni, nj))
        continue;
      const int c = grid->component(ni, nj);
      if (std::find(out, out + n, c) == out + n) out[n++] = c;
    }
  return n;
}

bool FieldContext::connected(int ai, int aj, int bi, int bj) const {
  if (ai == bi && aj == bj) return true;
  if (is_passable(bi, bj)) {
    int comps[8];
    const int n = root_components(ai, aj, comps);
    return std::find(comps, comps + n, grid->component(bi, bj)) != comps + n;
  }
  if (!is_passable(ai, aj)) return false;
  const int c = grid->component(ai, aj);
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) {
      const int ni = bi + di, nj = bj + dj;
      if ((di || dj) && ni >= 0 && nj >= 0 && ni < width && nj < height && is_passable(ni, nj) &&
          grid->component(ni, nj) == c)
        return true;
    }
  return false;
}

void FieldContext::give_tiles(std::vector<Tile*>& tiles) {
  std::lock_guard<std::mutex> lock(mutex_);
  pool_.insert(pool_.end(), tiles.begin(), tiles.end());
  tiles.clear();
}

std::size_t FieldContext::pooled_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pool_.size() * sizeof(Tile);
}

std::size_t FieldContext::slab_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return slabs_.size() * kSlab * sizeof(Tile);
}

void DistanceField::Queue::enlarge() {
  // Full (or short of room, or without storage): double, unrolling the ring from head.
  const std::size_t cap = std::max<std::size_t>(64, 2 * capacity());
  auto bigger = std::make_unique<Entry[]>(cap);
  for (std::size_t k = head; k != tail; ++k) bigger[k - head] = ring[k & mask];
  tail -= head;
  head = 0;
  ring = std::move(bigger);
  mask = cap - 1;
}

void DistanceField::prefetch(const Entry* e) const {
  if (!e) return;
  const Tile* t =
      table_[static_cast<std::size_t>((e->j >> kTileBits) * tiles_x_ + (e->i >> kTileBits))].load(
          std::memory_order_relaxed);
  __builtin_prefetch(&t->v[offset(e->i, e->j)], 1);
}

DistanceField::DistanceField(FieldContext& map, int i, int j, bool sixteen)
    : map_(&map),
      ri_(i),
      rj_(j),
      tiles_x_((map.width + kTile - 1) >> kTileBits),
      tiles_y_((map.height + kTile - 1) >> kTileBits),
      table_(new std::atomic<Tile*>[static_cast<std::size_t>(tiles_x_) *
                                    static_cast<std::size_t>(tiles_y_)]),
      sixteen_(sixteen) {
  const std::size_t n = static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_);
  for (std::size_t k = 0; k < n; ++k) table_[k].store(nullptr, std::memory_order_relaxed);
  num_root_comps_ = map.root_components(i, j, root_comps_);
  std::lock_guard<std::mutex> lock(mutex_);
  tile_for_write(i, j)->store(offset(i, j), 0.0f);
  settled_.store(1, std::memory_order_relaxed);
  expand(tile_for_write(i, j), i, j, 0.0f);
  exhausted_ = queues_[0].empty() && queues_[1].empty() && queues_[2].empty();
  update_bytes();
}

DistanceField::~DistanceField() {
  map_->give_tiles(owned_);
}

bool DistanceField::reachable(int i, int j) const {
  if (i == ri_ && j == rj_) return true;
  if (i < 0 || j < 0 || i >= map_->width || j >= map_->height || !map_->is_passable(i, j))
    return false;
  const int c = map_->grid->component(i, j);
  return std::find(root_comps_, root_comps_ + num_root_comps_, c) != root_comps_ + num_root_comps_;
}

Tile* DistanceField::tile_for_write(int i, int j) {
  auto& slot = table_[static_cast<std::size_t>((j >> kTileBits) * tiles_x_ + (i >> kTileBits))];
  Tile* t = slot.load(std::memory_order_relaxed);
  if (t) return t;
  t = map_->take_tile(i >> kTileBits, j >> kTileBits);
  owned_.push_back(t);
  slot.store(t, std::memory_order_release);
  return t;
}

void DistanceField::expand_long(int i, int j, float d) {
  static constexpr int kSteps[8][2] = {{1, 2},   {2, 1},   {2, -1}, {1, -2},
                                       {-1, -2}, {-2, -1}, {-2, 1}, {-1, 2}};
  const int w = map_->width, h = map_->height;
  const float nd = d + map_->knight;
  for (const auto& s : kSteps) {
    const int ni = i + s[0], nj = j + s[1];
    if (ni < 0 || nj < 0 || ni >= w || nj >= h || !map_->is_passable(ni, nj) ||
        !long_step_open(*map_, i, j, s[0], s[1]))
      continue;
    Tile* nt = tile_for_write(ni, nj);
    const int c = offset(ni, nj);
    const float v = nt->load(c);
    if (v >= 0.0f || !(nd < -v)) continue;
    nt->store(c, -nd);
    queues_[2].push({nd, ni, nj});
  }
}

void DistanceField::expand(Tile* t, int i, int j, float d) {
  if (sixteen_) expand_long(i, j, d);
  const int w = map_->width, h = map_->height;
  const int li = i & (kTile - 1), lj = j & (kTile - 1);
  if (li > 0 && lj > 0 && li < kTile - 1 && lj < kTile - 1) {
    // All eight neighbours in this cell's tile, where cells off passable ground or beyond the
    // grid read as settled: no lookups but the tile's.
    // Without branches on the outcome (which no predictor guesses): a cell is improved when its
    // value is below -nd (tentative above nd, or unreached at -infinity; settled and closed
    // cells are >= 0); its value is stored back either way and the entry written at the tail,
    // which moves on only for an improvement.
    Queue& straight = queues_[0];
    Queue& diagonal = queues_[1];
    straight.make_room(4);
    diagonal.make_room(4);
    const int o = offset(i, j);
    const float ns = d + map_->step, nd = d + map_->diag;
    auto relax = [&](Queue& q, int di, int dj, float value) {
      const int c = o + dj * kTile + di;
      const float v = t->load(c);
      const bool better = v < -value;
      t->store(c, better ? -value : v);
      q.ring[q.tail & q.mask] = Entry{value, i + di, j + dj};
      q.tail += better;
    };
    relax(straight, -1, 0, ns);
    relax(straight, 1, 0, ns);
    relax(straight, 0, -1, ns);
    relax(straight, 0, 1, ns);
    relax(diagonal, -1, -1, nd);
    relax(diagonal, 1, -1, nd);
    relax(diagonal, -1, 1, nd);
    relax(diagonal, 1, 1, nd);
    return;
  }
  for (int dj = -1; dj <= 1; ++dj) {
    const int nj = j + dj;
    if (nj < 0 || nj >= h) continue;
    for (int di = -1; di <= 1; ++di) {
      const int ni = i + di;
      if ((!di && !dj) || ni < 0 || ni >= w || !map_->is_passable(ni, nj)) continue;
      const bool diagonal = di && dj;
      const float nd = d + (diagonal ? map_->diag : map_->step);
      Tile* nt = tile_for_write(ni, nj);
      const int c = offset(ni, nj);
      const float v = nt->load(c);
      // Settled cells (v >= 0) hold at most d < nd (or are closed: +infinity); else -v is the
      // tentative value.
      if (v >= 0.0f || !(nd < -v)) continue;
      nt->store(c, -nd);
      queues_[diagonal].push({nd, ni, nj});
    }
  }
}

void DistanceField::grow(int ti, int tj, double limit) {
  if (exhausted_) return;
  std::size_t count = 0;
  while (true) {
    if (ti >= 0 && settled(ti, tj) >= 0.0f) break;
    const float k0 = queues_[0].empty() ? INFINITY : queues_[0].front().d;
    const float k1 = queues_[1].empty() ? INFINITY : queues_[1].front().d;
    const float k2 = queues_[2].empty() ? INFINITY : queues_[2].front().d;
    if (k0 == INFINITY && k1 == INFINITY && k2 == INFINITY) {
      exhausted_ = true;
      break;
    }
    // Ties: the straight steps first, then the diagonal ones (as with two queues), then the long.
    Queue& q = queues_[k2 < std::min(k0, k1) ? 2 : k1 < k0 ? 1 : 0];
    const Entry e = q.front();
    if (static_cast<double>(e.d) > limit) break;
    q.pop();
    // The cells popped next: their tiles are far apart along the front.
    constexpr std::size_t kAhead = 8;
    prefetch(queues_[0].peek(kAhead));
    prefetch(queues_[1].peek(kAhead));
    if (sixteen_) prefetch(queues_[2].peek(kAhead));
    Tile* t =
        table_[static_cast<std::size_t>((e.j >> kTileBits) * tiles_x_ + (e.i >> kTileBits))].load(
            std::memory_order_relaxed);
    const int c = offset(e.i, e.j);
    if (t->load(c) >= 0.0f) continue;  // settled: a stale entry
    t->store(c, e.d);
    ++count;
    expand(t, e.i, e.j, e.d);
  }
  if (exhausted_)
    for (Queue& q : queues_) q.release();
  settled_.fetch_add(count, std::memory_order_relaxed);
  update_bytes();
}

void DistanceField::update_bytes() {
  const std::size_t n = static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_);
  bytes_.store(
      sizeof(*this) + n * sizeof(std::atomic<Tile*>) + owned_.capacity() * sizeof(Tile*) +
          owned_.size() * sizeof(Tile) +
          (queues_[0].capacity() + queues_[1].capacity() + queues_[2].capacity()) * sizeof(Entry),
      std::memory_order_relaxed);
}

float DistanceField::distance(int i, int j) {
  const float v = settled(i, j);
  if (v >= 0.0f) return v;
  if (!reachable(i, j)) return INFINITY;
  std::lock_guard<std::mutex> lock(mutex_);
  grow(i, j, INFINITY);
  return settled(i, j);
}

double DistanceField::truncated(int i, int j, double limit) {
  float v = settled(i, j);
  if (v >= 0.0f) return v == INFINITY ? INFINITY : std::min(static_cast<double>(v), limit);
  if (!reachable(i, j)) return INFINITY;
  std::lock_guard<std::mutex> lock(mutex_);
  grow(i, j, limit);
  v = settled(i, j);
  // Not settled with every key up to `limit` popped: the distance exceeds the limit.
  return v >= 0.0f ? std::min(static_cast<double>(v), limit) : limit;
}

void DistanceField::grow_to(double limit) {
  std::lock_guard<std::mutex> lock(mutex_);
  grow(-1, -1, limit);
}

}  // namespace scantour::motion::detail
