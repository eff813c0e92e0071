#pragma once
// parallel_for: one loop body run for every index of [0, count) on a few threads, the one thread
// pool of the library (viewpoints, cost matrices, studies). Time O(count) body calls plus one
// thread start per worker; memory O(workers).

#include <cstddef>
#include <functional>
#include <type_traits>

namespace scantour {

/// The number of workers parallel_for(count, threads, ...) runs: min(threads, count), at least 1
/// (also for count = 0). Size per-worker scratch with it. Throws std::invalid_argument when
/// threads < 1.
std::size_t parallel_workers(std::size_t count, int threads);

namespace detail {
void parallel_for_workers(std::size_t count, int threads,
                          const std::function<void(std::size_t, std::size_t)>& body);
}  // namespace detail

/// Calls body(i) or body(i, worker) exactly once for every i in [0, count), on
/// parallel_workers(count, threads) workers; `worker` in [0, parallel_workers(count, threads))
/// names the worker, for scratch buffers kept per worker. The calling thread is worker 0; with
/// one worker the loop runs in order on the calling thread and starts no thread.
///
/// Indices are handed out one at a time in increasing order to whichever worker is free, so
/// which worker runs an index depends on timing, never on the result. Results do not depend on
/// the thread count when the body writes only to slots owned by its index (and worker scratch
/// carries nothing from one index to the next); the function itself adds no other order.
///
/// Errors: when a body throws, no further index is handed out, the workers finish the indices
/// they already hold, and the exception of the smallest index that threw is rethrown here after
/// every worker has stopped: for a deterministic body, the exception a plain loop would throw.
/// Bodies that report errors as Status should write them to per-index slots; the caller then
/// takes the first one. Throws std::invalid_argument when threads < 1. If the system cannot
/// start a thread, the loop runs on the workers it could start (at least the calling thread).
template <class Body>
void parallel_for(std::size_t count, int threads, Body&& body) {
  if constexpr (std::is_invocable_v<Body&, std::size_t, std::size_t>) {
    detail::parallel_for_workers(count, threads, std::ref(body));  // the body is not copied
  } else {
    static_assert(std::is_invocable_v<Body&, std::size_t>,
                  "parallel_for: the body takes (index) or (index, worker)");
    detail::parallel_for_workers(count, threads, [&body](std::size_t i, std::size_t) { body(i); });
  }
}

}  // namespace scantour
