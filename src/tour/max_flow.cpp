// Dinic's maximum flow (max_flow.hpp): BFS levels, blocking flows by DFS with edge pointers.

#include "max_flow.hpp"

#include <algorithm>
#include <limits>

namespace scantour::tour::detail {
namespace {
constexpr double kEps = 1e-12;
}

MaxFlow::MaxFlow(int nodes) : head_(static_cast<std::size_t>(nodes)) {}

void MaxFlow::add_edge(int a, int b, double cap) {
  if (a == b || !(cap > 0.0)) return;
  head_[static_cast<std::size_t>(a)].push_back(static_cast<int>(edges_.size()));
  edges_.push_back({b, cap, 0.0});
  head_[static_cast<std::size_t>(b)].push_back(static_cast<int>(edges_.size()));
  edges_.push_back({a, cap, 0.0});
}

bool MaxFlow::levels(int s, int t) {
  level_.assign(head_.size(), -1);
  std::vector<int> queue = {s};
  level_[static_cast<std::size_t>(s)] = 0;
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const int v = queue[i];
    for (int e : head_[static_cast<std::size_t>(v)]) {
      const Edge& ed = edges_[static_cast<std::size_t>(e)];
      if (ed.cap - ed.flow > kEps && level_[static_cast<std::size_t>(ed.to)] < 0) {
        level_[static_cast<std::size_t>(ed.to)] = level_[static_cast<std::size_t>(v)] + 1;
        queue.push_back(ed.to);
      }
    }
  }
  return level_[static_cast<std::size_t>(t)] >= 0;
}

double MaxFlow::push(int v, int t, double f) {
  if (v == t) return f;
  auto& it = next_[static_cast<std::size_t>(v)];
  const auto& out = head_[static_cast<std::size_t>(v)];
  for (; it < static_cast<int>(out.size()); ++it) {
    const int e = out[static_cast<std::size_t>(it)];
    Edge& ed = edges_[static_cast<std::size_t>(e)];
    if (ed.cap - ed.flow <= kEps ||
        level_[static_cast<std::size_t>(ed.to)] != level_[static_cast<std::size_t>(v)] + 1)
      continue;
    const double got = push(ed.to, t, std::min(f, ed.cap - ed.flow));
    if (got > kEps) {
      ed.flow += got;
      edges_[static_cast<std::size_t>(e ^ 1)].flow -= got;
      return got;
    }
  }
  return 0.0;
}

double MaxFlow::run(int s, int t, double limit) {
  for (Edge& e : edges_) e.flow = 0.0;
  double total = 0.0;
  while (total < limit && levels(s, t)) {
    next_.assign(head_.size(), 0);
    while (total < limit) {
      const double f = push(s, t, std::numeric_limits<double>::infinity());
      if (!(f > kEps)) break;
      total += f;
    }
  }
  return total;
}

std::vector<char> MaxFlow::source_side(int s) const {
  std::vector<char> in(head_.size(), 0);
  std::vector<int> stack = {s};
  in[static_cast<std::size_t>(s)] = 1;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int e : head_[static_cast<std::size_t>(v)]) {
      const Edge& ed = edges_[static_cast<std::size_t>(e)];
      if (ed.cap - ed.flow > kEps && !in[static_cast<std::size_t>(ed.to)]) {
        in[static_cast<std::size_t>(ed.to)] = 1;
        stack.push_back(ed.to);
      }
    }
  }
  return in;
}

}  // namespace scantour::tour::detail
