// The Split step (tour/split.hpp) against an exact enumeration of every way to cut small tours
// into shifts (issue 25: at least 200 random instances, up to 8 stops and 3 shifts).

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scantour/tour/split.hpp"

namespace scantour::tour {
namespace {

/// The split's objective, as a triple compared lexicographically.
struct Score {
  double left_out = 0.0;
  int shifts = 0;
  double duration = 0.0;
};

bool less(const Score& a, const Score& b) {
  if (std::abs(a.left_out - b.left_out) > 1e-9) return a.left_out < b.left_out;
  if (a.shifts != b.shifts) return a.shifts < b.shifts;
  return a.duration < b.duration - 1e-9;
}

double node_value(const SplitProblem& p, std::size_t i) {
  return p.node_value.empty() ? 1.0 : p.node_value[i];
}
double leg_value(const SplitProblem& p, std::size_t i) {
  return p.leg_value.empty() ? 0.0 : p.leg_value[i];
}

double total_value(const SplitProblem& p) {
  double t = 0.0;
  for (std::size_t i = 0; i < p.service.size(); ++i) t += node_value(p, i);
  for (std::size_t i = 0; i + 1 < p.service.size(); ++i) t += leg_value(p, i);
  return t;
}

/// Every cut set: at node i either leave it out or start a shift of any vehicle with shifts left
/// that ends at any later node within that vehicle's limit. Vehicles one by one (no pooling).
void enumerate(const SplitProblem& p, std::size_t i, std::vector<int>& used, double covered,
               int shifts, double duration, bool& any, Score& best) {
  const std::size_t n = p.service.size();
  if (i == n) {
    const Score s{total_value(p) - covered, shifts, duration};
    if (!any || less(s, best)) best = s;
    any = true;
    return;
  }
  enumerate(p, i + 1, used, covered, shifts, duration, any, best);
  for (std::size_t v = 0; v < p.vehicles.size(); ++v) {
    if (used[v] >= p.vehicles[v].shifts) continue;
    double cov = 0.0;
    for (std::size_t e = i; e < n; ++e) {
      cov += node_value(p, e) + (e > i ? leg_value(p, e - 1) : 0.0);
      double d = p.vehicles[v].overhead + p.vehicles[v].from_depot[i] + p.vehicles[v].to_depot[e];
      for (std::size_t k = i; k <= e; ++k) d += p.service[k] + (k > i ? p.leg[k - 1] : 0.0);
      if (d > p.vehicles[v].max_shift + 1e-9) continue;
      ++used[v];
      enumerate(p, e + 1, used, covered + cov, shifts + 1, duration + d, any, best);
      --used[v];
    }
  }
}

Score exact(const SplitProblem& p) {
  std::vector<int> used(p.vehicles.size(), 0);
  bool any = false;
  Score best;
  enumerate(p, 0, used, 0.0, 0, 0.0, any, best);
  return best;
}

/// A first-fit cut: each shift takes nodes while they fit, the vehicles in turn; a node that
/// does not fit a fresh shift is left out. What a split that is not optimal looks like.
Score greedy(const SplitProblem& p) {
  const std::size_t n = p.service.size();
  std::vector<int> used(p.vehicles.size(), 0);
  Score s;
  double covered = 0.0;
  std::size_t v = 0, i = 0;
  while (i < n) {
    while (v < p.vehicles.size() && used[v] >= p.vehicles[v].shifts) ++v;
    if (v == p.vehicles.size()) break;
    std::size_t e = i;
    if (shift_duration(p, static_cast<int>(v), i, i) > p.vehicles[v].max_shift) {
      ++i;
      continue;
    }
    while (e + 1 < n && shift_duration(p, static_cast<int>(v), i, e + 1) <= p.vehicles[v].max_shift)
      ++e;
    for (std::size_t k = i; k <= e; ++k)
      covered += node_value(p, k) + (k > i ? leg_value(p, k - 1) : 0.0);
    s.duration += shift_duration(p, static_cast<int>(v), i, e);
    ++s.shifts;
    ++used[v];
    i = e + 1;
  }
  s.left_out = total_value(p) - covered;
  return s;
}

SplitProblem random_problem(std::mt19937& rng) {
  std::uniform_int_distribution<int> nodes(1, 8), fleet(1, 3), coin(0, 1), value(1, 3);
  std::uniform_real_distribution<double> service(0.0, 30.0), leg(0.0, 60.0), transit(5.0, 90.0),
      overhead(0.0, 20.0), limit(60.0, 320.0);
  SplitProblem p;
  const int n = nodes(rng);
  for (int i = 0; i < n; ++i) p.service.push_back(service(rng));
  for (int i = 0; i + 1 < n; ++i) p.leg.push_back(leg(rng));
  if (coin(rng))
    for (int i = 0; i < n; ++i) p.node_value.push_back(value(rng));
  if (coin(rng))
    for (int i = 0; i + 1 < n; ++i) p.leg_value.push_back(value(rng) - 1);
  // Up to 3 shifts in all: one vehicle, or two (the second a copy of the first, pooled, or not).
  const int shifts = fleet(rng);
  const int vehicles = shifts >= 2 ? 1 + coin(rng) : 1;
  for (int v = 0; v < vehicles; ++v) {
    SplitVehicle h;
    if (v == 1 && coin(rng)) {
      h = p.vehicles[0];
    } else {
      for (int i = 0; i < n; ++i) h.from_depot.push_back(transit(rng));
      for (int i = 0; i < n; ++i) h.to_depot.push_back(transit(rng));
      h.overhead = overhead(rng);
      h.max_shift = limit(rng);
    }
    h.shifts = v == 0 ? shifts - (vehicles - 1) : 1;
    p.vehicles.push_back(h);
  }
  return p;
}

/// What split_tour returns is a split of the kind it claims: shifts in order and disjoint, each
/// within its vehicle's limit (recomputed), no vehicle over its shifts, the rest left out.
void expect_valid(const SplitProblem& p, const SplitResult& r) {
  std::vector<int> used(p.vehicles.size(), 0);
  std::vector<char> in(p.service.size(), 0);
  double total = 0.0;
  std::size_t next = 0;
  for (const SplitShift& s : r.shifts) {
    ASSERT_GE(s.first, next);
    ASSERT_LE(s.first, s.last);
    ASSERT_LT(s.last, p.service.size());
    const auto& h = p.vehicles[static_cast<std::size_t>(s.vehicle)];
    EXPECT_EQ(s.shift, used[static_cast<std::size_t>(s.vehicle)]);
    ++used[static_cast<std::size_t>(s.vehicle)];
    EXPECT_LE(used[static_cast<std::size_t>(s.vehicle)], h.shifts);
    double d = h.overhead + h.from_depot[s.first] + h.to_depot[s.last];
    for (std::size_t k = s.first; k <= s.last; ++k)
      d += p.service[k] + (k > s.first ? p.leg[k - 1] : 0.0);
    EXPECT_NEAR(s.duration, d, 1e-9);
    EXPECT_LE(d, h.max_shift + 1e-9);
    total += d;
    for (std::size_t k = s.first; k <= s.last; ++k) in[k] = 1;
    next = s.last + 1;
  }
  EXPECT_NEAR(r.duration, total, 1e-9);
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < in.size(); ++i)
    if (!in[i]) out.push_back(i);
  EXPECT_EQ(r.left_out, out);
}

TEST(Split, EqualsTheExactEnumerationOn300RandomInstances) {
  std::mt19937 rng(25);
  int greedy_worse = 0, with_cuts = 0, left_out = 0;
  for (int t = 0; t < 300; ++t) {
    SCOPED_TRACE("instance " + std::to_string(t));
    const SplitProblem p = random_problem(rng);
    const auto r = split_tour(p);
    ASSERT_TRUE(r.ok()) << r.status().message();
    expect_valid(p, *r);
    const Score e = exact(p);
    EXPECT_NEAR(r->value_left_out, e.left_out, 1e-9);
    EXPECT_EQ(static_cast<int>(r->shifts.size()), e.shifts);
    EXPECT_NEAR(r->duration, e.duration, 1e-6);
    // Never infeasible where a feasible split exists: where the enumeration keeps every node,
    // so does the split.
    if (e.left_out < 1e-9) {
      EXPECT_TRUE(r->left_out.empty());
    }
    const Score g = greedy(p);
    greedy_worse += less(e, g) ? 1 : 0;
    with_cuts += r->shifts.size() >= 2 ? 1 : 0;
    left_out += r->left_out.empty() ? 0 : 1;
    // The bound never exceeds a split that keeps every node.
    const SplitBound b = split_bound(p);
    if (r->left_out.empty()) {
      EXPECT_GE(b.shifts, 1);
      EXPECT_LE(b.shifts, static_cast<int>(r->shifts.size()));
      EXPECT_LE(b.duration, r->duration + 1e-6);
    }
  }
  // The comparison can fail: a first-fit cut loses to the optimum on many of these instances,
  // and they hold cuts into several shifts and nodes left out.
  EXPECT_GE(greedy_worse, 30);
  EXPECT_GE(with_cuts, 50);
  EXPECT_GE(left_out, 20);
}

SplitProblem line(int n, double service, double leg, double transit, double limit, int shifts) {
  SplitProblem p;
  p.service.assign(static_cast<std::size_t>(n), service);
  p.leg.assign(static_cast<std::size_t>(n - 1), leg);
  SplitVehicle h;
  h.from_depot.assign(static_cast<std::size_t>(n), transit);
  h.to_depot.assign(static_cast<std::size_t>(n), transit);
  h.max_shift = limit;
  h.shifts = shifts;
  p.vehicles.push_back(h);
  return p;
}

TEST(Split, OneShiftWhenTheLimitAllowsItAndItsDurationIsTheWholeDrive) {
  const SplitProblem p = line(5, 10.0, 20.0, 7.0, 1e6, 3);
  const auto r = split_tour(p);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->shifts.size(), 1u);
  EXPECT_DOUBLE_EQ(r->shifts[0].duration, 7.0 + 5 * 10.0 + 4 * 20.0 + 7.0);
  EXPECT_TRUE(r->left_out.empty());
}

TEST(Split, AStopThatFitsNoShiftAloneIsLeftOutAndNamed) {
  SplitProblem p = line(4, 10.0, 5.0, 5.0, 100.0, 3);
  p.service[2] = 95.0;  // 5 + 95 + 5 > 100 - nothing else
  const auto r = split_tour(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->left_out, std::vector<std::size_t>{2});
  EXPECT_EQ(r->too_long, std::vector<std::size_t>{2});
  EXPECT_EQ(r->shifts.size(), 2u);  // 0..1 and 3: the leg across 2 is not driven
  EXPECT_EQ(split_bound(p).shifts, 0);
}

TEST(Split, AFleetTooSmallLeavesOutTheLeastValue) {
  // Three nodes, each needs a shift of its own (limit 30: 10 + 10 + 10), one shift: the node of
  // value 5 is kept.
  SplitProblem p = line(3, 10.0, 50.0, 10.0, 30.0, 1);
  p.node_value = {1.0, 5.0, 2.0};
  const auto r = split_tour(p);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->shifts.size(), 1u);
  EXPECT_EQ(r->shifts[0].first, 1u);
  EXPECT_EQ(r->left_out, (std::vector<std::size_t>{0, 2}));
  EXPECT_TRUE(r->too_long.empty());
  EXPECT_DOUBLE_EQ(r->value_left_out, 3.0);
}

TEST(Split, PooledVehiclesShareTheirShiftsInTurn) {
  SplitProblem p = line(4, 10.0, 50.0, 10.0, 30.0, 2);
  p.vehicles.push_back(p.vehicles[0]);
  const auto r = split_tour(p);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->shifts.size(), 4u);
  EXPECT_EQ(r->shifts[0].vehicle, 0);
  EXPECT_EQ(r->shifts[1].vehicle, 1);
  EXPECT_EQ(r->shifts[2].vehicle, 0);
  EXPECT_EQ(r->shifts[2].shift, 1);
  EXPECT_EQ(r->shifts[3].shift, 1);
}

TEST(Split, RefusesAProblemWhoseSizesDisagreeOrWhoseFleetIsTooLarge) {
  SplitProblem p = line(3, 1.0, 1.0, 1.0, 10.0, 1);
  p.leg.push_back(1.0);
  EXPECT_FALSE(split_tour(p).ok());
  p = line(3, 1.0, 1.0, 1.0, 10.0, 1);
  p.vehicles[0].to_depot[1] = std::nan("");
  EXPECT_FALSE(split_tour(p).ok());
  p = line(3, 1.0, 1.0, 1.0, 10.0, 1);
  p.max_states = 16;  // (3 nodes + 1) x 2^4 count vectors: too many
  for (int v = 0; v < 3; ++v) {
    p.vehicles.push_back(p.vehicles[0]);
    p.vehicles.back().max_shift = 11.0 + v;  // distinct: not pooled
  }
  const auto r = split_tour(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("count vectors"), std::string::npos);
  p.vehicles.resize(2);  // 4 x 2 x 2 = 16 states: taken
  EXPECT_TRUE(split_tour(p).ok());
}

}  // namespace
}  // namespace scantour::tour
