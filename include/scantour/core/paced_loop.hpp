#pragma once
// paced_parallel_for: parallel_for under a time limit, for steps whose length is known only once
// they run (the visibility stage's rays). The loop runs in chunks; after each, the time the rest
// would take at the rate so far is compared with what the StopCondition leaves, and the loop
// fails as soon as the rest cannot fit, naming the time the whole step needs, rather than
// running to its end past the limit. Time: the loop's plus a clock read per chunk.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <string>

#include "scantour/core/parallel.hpp"
#include "scantour/core/status.hpp"
#include "scantour/core/stop_condition.hpp"

namespace scantour {

namespace detail {
/// The BudgetSpent (or Cancelled) status of a paced loop that stopped after `done` of `count`
/// items in `spent` s, the rest estimated at `need` s with `left` s of the limit.
Status pace_exceeded(const std::string& what, const std::string& items, std::size_t count,
                     std::size_t done, double spent, double need, double left, bool cancelled);
}  // namespace detail

/// body(i, worker) for every i in [0, count), as parallel_for. With `stop` null, one
/// parallel_for. Else in chunks (the first about 1% of the items, at least 16 per worker; then
/// 5%); after each chunk but the last, fails (the items after it not run) when `stop` was
/// cancelled or when the rest, at the rate so far, needs more than stop->remaining_seconds().
/// `what` names the step ("the visibility stage's rays"), `items` the items' noun ("POI").
/// `after`: the work that follows the loop in the same step, as a multiple of the loop's whole
/// time (counted in the need: the rest fits when rest + after x (spent + rest) <= what is left).
/// Which items run depends on the clock; what each computes does not.
template <class Body>
Status paced_parallel_for(std::size_t count, int threads, const StopCondition* stop,
                          const std::string& what, const std::string& items, Body&& body,
                          double after = 0.0) {
  if (!stop) {
    parallel_for(count, threads, body);
    return Status::Ok();
  }
  const std::size_t workers = parallel_workers(count, threads);
  const std::size_t first = std::min(count, std::max(16 * workers, count / 100));
  const std::size_t later = std::max(first, count / 20);
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t begin = 0; begin < count;) {
    const std::size_t n = std::min(begin == 0 ? first : later, count - begin);
    parallel_for(n, threads, [&](std::size_t i, std::size_t worker) { body(begin + i, worker); });
    begin += n;
    if (begin == count) break;
    const double spent =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rest = spent / static_cast<double>(begin) * static_cast<double>(count - begin);
    const double need = rest + after * (spent + rest);
    const auto left = stop->remaining_seconds();
    if (stop->cancelled() || (left && need > *left))
      return detail::pace_exceeded(what, items, count, begin, spent, need, left.value_or(0.0),
                                   stop->cancelled());
  }
  return Status::Ok();
}

}  // namespace scantour
