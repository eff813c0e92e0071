// The Split step (tour/split.hpp): the exact dynamic programme over (node, shifts used per
// vehicle group) and the lower bounds of a split.

#include "scantour/tour/split.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace scantour::tour {
namespace {

bool finite_nonneg(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x) && x >= 0.0; });
}

Status check_list(const std::vector<double>& v, std::size_t n, bool may_be_empty,
                  const std::string& name) {
  if (v.empty() && may_be_empty) return Status::Ok();
  if (v.size() != n)
    return Status::Invalid("split: " + name + " has " + std::to_string(v.size()) +
                           " entries, not " + std::to_string(n));
  if (!finite_nonneg(v))
    return Status::Invalid("split: " + name + " holds a value < 0 or not finite");
  return Status::Ok();
}

/// Vehicles with the same depots, overhead and limit, pooled: their shifts are interchangeable.
struct Group {
  int vehicle = 0;  ///< the first member (its numbers stand for the group's)
  std::vector<int> members;
  int shifts = 0;
  std::size_t stride = 1;
};

bool same(const SplitVehicle& a, const SplitVehicle& b) {
  return a.from_depot == b.from_depot && a.to_depot == b.to_depot && a.overhead == b.overhead &&
         a.max_shift == b.max_shift;
}

std::vector<Group> group_vehicles(const SplitProblem& p) {
  std::vector<Group> groups;
  for (int v = 0; v < static_cast<int>(p.vehicles.size()); ++v) {
    if (p.vehicles[v].shifts <= 0) continue;
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
      return same(p.vehicles[g.vehicle], p.vehicles[v]);
    });
    if (it == groups.end()) it = groups.insert(groups.end(), Group{v, {}, 0, 1});
    it->members.push_back(v);
    it->shifts += p.vehicles[v].shifts;
  }
  return groups;
}

/// A state's best: value covered (more is better), then duration (less is better).
struct Label {
  double covered = -1.0, duration = 0.0;
  std::size_t from_node = 0, from_state = 0;
  int group = -1;  ///< the group of the shift that ended here; -1: the node before was left out
  bool reached() const { return covered >= 0.0; }
};

bool better(double cov_a, double dur_a, const Label& b, double scale) {
  if (!b.reached()) return true;
  const double eps = 1e-12 * scale;
  if (cov_a > b.covered + eps) return true;
  if (cov_a < b.covered - eps) return false;
  return dur_a < b.duration - eps;
}

/// The shifts of group members: the group's i-th shift in tour order goes to the members in
/// turn (two cars' first shifts, then their second ones), a member whose shifts are used up
/// skipped.
void assign_members(const SplitProblem& p, const std::vector<Group>& groups,
                    std::vector<SplitShift>& shifts, const std::vector<int>& group_of) {
  std::vector<int> next(groups.size(), 0);
  std::vector<int> used(p.vehicles.size(), 0);
  for (std::size_t k = 0; k < shifts.size(); ++k) {
    const Group& g = groups[static_cast<std::size_t>(group_of[k])];
    int& turn = next[static_cast<std::size_t>(group_of[k])];
    for (std::size_t tries = 0; tries < g.members.size(); ++tries) {
      const int v = g.members[static_cast<std::size_t>(turn) % g.members.size()];
      turn = (turn + 1) % static_cast<int>(g.members.size());
      if (used[static_cast<std::size_t>(v)] < p.vehicles[static_cast<std::size_t>(v)].shifts) {
        shifts[k].vehicle = v;
        shifts[k].shift = used[static_cast<std::size_t>(v)]++;
        break;
      }
    }
  }
}

}  // namespace

Status SplitProblem::validate() const {
  const std::size_t n = service.size();
  if (auto s = check_list(service, n, true, "service"); !s.ok()) return s;
  if (auto s = check_list(leg, n == 0 ? 0 : n - 1, n <= 1, "leg"); !s.ok()) return s;
  if (auto s = check_list(node_value, n, true, "node_value"); !s.ok()) return s;
  if (auto s = check_list(leg_value, n == 0 ? 0 : n - 1, true, "leg_value"); !s.ok()) return s;
  for (std::size_t v = 0; v < vehicles.size(); ++v) {
    const SplitVehicle& h = vehicles[v];
    const std::string w = "vehicle " + std::to_string(v) + "'s ";
    if (auto s = check_list(h.from_depot, n, false, w + "from_depot"); !s.ok()) return s;
    if (auto s = check_list(h.to_depot, n, false, w + "to_depot"); !s.ok()) return s;
    if (!finite_nonneg({h.overhead, h.max_shift}) || h.shifts < 0)
      return Status::Invalid("split: " + w + "overhead, max_shift or shifts is < 0 or not finite");
  }
  return Status::Ok();
}

double shift_duration(const SplitProblem& p, int v, std::size_t first, std::size_t last) {
  const SplitVehicle& h = p.vehicles[static_cast<std::size_t>(v)];
  double inner = 0.0;
  for (std::size_t e = first; e <= last; ++e)
    inner += (e > first ? p.leg[e - 1] : 0.0) + p.service[e];
  return h.overhead + h.from_depot[first] + inner + h.to_depot[last];
}

Result<SplitResult> split_tour(const SplitProblem& p) {
  if (auto s = p.validate(); !s.ok()) return s;
  const std::size_t n = p.service.size();
  std::vector<Group> groups = group_vehicles(p);
  std::size_t states = 1;
  for (Group& g : groups) {
    g.stride = states;
    if (states > p.max_states / (n + 1) / static_cast<std::size_t>(g.shifts + 1))
      return Status::Invalid(
          "split: " + std::to_string(n) +
          " nodes and the fleet's count vectors of shifts per distinct vehicle make more than " +
          std::to_string(p.max_states) +
          " states (vehicles with the same depots, overhead and limit are pooled into one)");
    states *= static_cast<std::size_t>(g.shifts + 1);
  }
  auto node_value = [&](std::size_t i) { return p.node_value.empty() ? 1.0 : p.node_value[i]; };
  auto leg_value = [&](std::size_t i) { return p.leg_value.empty() ? 0.0 : p.leg_value[i]; };
  auto count = [&](std::size_t s, const Group& g) {
    return static_cast<int>((s / g.stride) % static_cast<std::size_t>(g.shifts + 1));
  };
  double scale = 1.0;
  for (std::size_t i = 0; i < n; ++i) scale += node_value(i) + p.service[i];
  for (std::size_t i = 0; i + 1 < n; ++i) scale += leg_value(i) + p.leg[i];
  std::vector<std::vector<Label>> best(n + 1, std::vector<Label>(states));
  best[0][0].covered = 0.0;
  auto relax = [&](std::size_t j, std::size_t s, double cov, double dur, std::size_t fj,
                   std::size_t fs, int g) {
    Label& b = best[j][s];
    if (!better(cov, dur, b, scale)) return;
    b = Label{cov, dur, fj, fs, g};
  };
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t s = 0; s < states; ++s) {
      const Label here = best[j][s];
      if (!here.reached()) continue;
      relax(j + 1, s, here.covered, here.duration, j, s, -1);  // node j left out
      for (std::size_t gi = 0; gi < groups.size(); ++gi) {
        const Group& g = groups[gi];
        if (count(s, g) >= g.shifts) continue;
        const SplitVehicle& h = p.vehicles[static_cast<std::size_t>(g.vehicle)];
        double inner = 0.0, cov = 0.0;
        for (std::size_t e = j; e < n; ++e) {
          inner += (e > j ? p.leg[e - 1] : 0.0) + p.service[e];
          cov += node_value(e) + (e > j ? leg_value(e - 1) : 0.0);
          if (h.overhead + inner > h.max_shift) break;  // only grows with e
          const double dur = h.overhead + h.from_depot[j] + inner + h.to_depot[e];
          if (dur > h.max_shift) continue;
          relax(e + 1, s + g.stride, here.covered + cov, here.duration + dur, j, s,
                static_cast<int>(gi));
        }
      }
    }
  // The end: most value covered, then fewest shifts, then least time.
  auto shifts_in = [&](std::size_t s) {
    int k = 0;
    for (const Group& g : groups) k += count(s, g);
    return k;
  };
  std::size_t end = 0;
  for (std::size_t s = 1; s < states; ++s) {
    const Label& a = best[n][s];
    const Label& b = best[n][end];
    if (!a.reached()) continue;
    const double eps = 1e-12 * scale;
    if (a.covered > b.covered + eps ||
        (a.covered >= b.covered - eps &&
         (shifts_in(s) < shifts_in(end) ||
          (shifts_in(s) == shifts_in(end) && a.duration < b.duration - eps))))
      end = s;
  }
  SplitResult out;
  std::vector<int> group_of;
  std::vector<char> in_shift(n, 0);
  for (std::size_t j = n, s = end; j > 0;) {
    const Label& l = best[j][s];
    if (l.group >= 0) {
      const Group& g = groups[static_cast<std::size_t>(l.group)];
      SplitShift sh;
      sh.first = l.from_node;
      sh.last = j - 1;
      sh.duration = shift_duration(p, g.vehicle, sh.first, sh.last);
      out.shifts.push_back(sh);
      group_of.push_back(l.group);
      for (std::size_t i = sh.first; i <= sh.last; ++i) in_shift[i] = 1;
    }
    j = l.from_node;
    s = l.from_state;
  }
  std::reverse(out.shifts.begin(), out.shifts.end());
  std::reverse(group_of.begin(), group_of.end());
  assign_members(p, groups, out.shifts, group_of);
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) total += node_value(i);
  for (std::size_t i = 0; i + 1 < n; ++i) total += leg_value(i);
  out.value_left_out = std::max(0.0, total - best[n][end].covered);
  for (const SplitShift& sh : out.shifts) out.duration += sh.duration;
  for (std::size_t i = 0; i < n; ++i) {
    if (in_shift[i]) continue;
    out.left_out.push_back(i);
    bool fits = false;
    for (const Group& g : groups)
      fits = fits || shift_duration(p, g.vehicle, i, i) <=
                         p.vehicles[static_cast<std::size_t>(g.vehicle)].max_shift;
    if (!fits) out.too_long.push_back(i);
  }
  return out;
}

SplitBound split_bound(const SplitProblem& p) {
  SplitBound b;
  const std::size_t n = p.service.size();
  if (n == 0 || p.validate().ok() == false) return b;
  double limit = 0.0, per_shift = std::numeric_limits<double>::infinity();
  bool any = false;
  for (int v = 0; v < static_cast<int>(p.vehicles.size()); ++v) {
    const SplitVehicle& h = p.vehicles[static_cast<std::size_t>(v)];
    if (h.shifts <= 0) continue;
    any = true;
    limit = std::max(limit, h.max_shift);
    const double f = *std::min_element(h.from_depot.begin(), h.from_depot.end());
    const double t = *std::min_element(h.to_depot.begin(), h.to_depot.end());
    per_shift = std::min(per_shift, h.overhead + f + t);
  }
  if (!any) return b;
  for (std::size_t i = 0; i < n; ++i) {
    bool fits = false;
    for (int v = 0; v < static_cast<int>(p.vehicles.size()); ++v)
      fits =
          fits || (p.vehicles[static_cast<std::size_t>(v)].shifts > 0 &&
                   shift_duration(p, v, i, i) <= p.vehicles[static_cast<std::size_t>(v)].max_shift);
    if (!fits) return b;
  }
  double work = 0.0;
  for (double s : p.service) work += s;
  for (double l : p.leg) work += l;
  std::vector<double> legs = p.leg;
  std::sort(legs.begin(), legs.end(), std::greater<>());
  // k shifts: at least k * per_shift + work - (the k - 1 longest legs), within k * limit.
  double cut = 0.0;
  for (std::size_t k = 1; k <= n; ++k) {
    if (k >= 2) cut += legs[k - 2];
    const double least = static_cast<double>(k) * per_shift + work - cut;
    if (b.shifts == 0 && least <= static_cast<double>(k) * limit) {
      b.shifts = static_cast<int>(k);
      b.duration = least;
    } else if (b.shifts > 0) {
      b.duration = std::min(b.duration, least);
    }
  }
  return b;
}

}  // namespace scantour::tour
