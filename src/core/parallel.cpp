#include "scantour/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "scantour/core/paced_loop.hpp"
#include "scantour/core/text.hpp"

namespace scantour {

std::size_t parallel_workers(std::size_t count, int threads) {
  if (threads < 1)
    throw std::invalid_argument("parallel_for: threads must be at least 1, not " +
                                std::to_string(threads));
  return std::max<std::size_t>(1, std::min<std::size_t>(count, static_cast<std::size_t>(threads)));
}

namespace detail {

void parallel_for_workers(std::size_t count, int threads,
                          const std::function<void(std::size_t, std::size_t)>& body) {
  const std::size_t workers = parallel_workers(count, threads);
  if (workers == 1) {
    for (std::size_t i = 0; i < count; ++i) body(i, 0);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::size_t error_index = std::numeric_limits<std::size_t>::max();
  std::exception_ptr error;
  auto run = [&](std::size_t worker) {
    while (!failed.load(std::memory_order_acquire)) {
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= count) return;
      try {
        body(i, worker);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        failed.store(true, std::memory_order_release);
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t w = 1; w < workers; ++w) {
    try {
      pool.emplace_back(run, w);
    } catch (const std::system_error&) {
      break;  // run on the workers started so far
    }
  }
  run(0);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace detail
}  // namespace scantour

namespace scantour::detail {

Status pace_exceeded(const std::string& what, const std::string& items, std::size_t count,
                     std::size_t done, double spent, double need, double left, bool cancelled) {
  if (cancelled) return Status::Cancelled("cancelled in " + what);
  return Status::BudgetSpent(
      "the time limit ran out in " + what + ": it needs about " + seconds_text(spent + need) +
      " for " + count_text(count, items) + " (" + seconds_text(spent) + " for the first " +
      std::to_string(done) + "), and " + seconds_text(std::max(0.0, left)) +
      " of the limit were left for " + std::to_string(count - done) + " more");
}

}  // namespace scantour::detail
