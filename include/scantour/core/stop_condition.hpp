#pragma once
// When a search must stop: a deadline, an iteration budget and a cancel flag, passed in by the
// caller (in the manner of OMPL's PlannerTerminationCondition). Nothing in scantour searches
// without one. Copies share the cancel flags; a stage's share of a budget is `sub()`; several
// conditions combine with `any_of()` (stop when the first of them would).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <optional>
#include <vector>

namespace scantour {

class StopCondition {
 public:
  using Clock = std::chrono::steady_clock;

  /// No limit at all (for searches bounded by their own structure, and for tests).
  static StopCondition never() { return StopCondition(); }
  /// Stop after `seconds` of wall time from now.
  static StopCondition after_seconds(double seconds) {
    StopCondition s;
    s.deadline_ = Clock::now() + to_duration(seconds);
    return s;
  }
  /// Stop after `n` iterations (expansions, moves, ...).
  static StopCondition after_iterations(std::size_t n) {
    StopCondition s;
    s.max_iterations_ = n;
    return s;
  }
  /// Both limits; whichever comes first.
  static StopCondition either(double seconds, std::size_t n) {
    StopCondition s = after_seconds(seconds);
    s.max_iterations_ = n;
    return s;
  }

  /// Stops as soon as any of `conditions` would: the earliest deadline, the smallest iteration
  /// budget and every cancel flag. any_of({}) is never().
  static StopCondition any_of(std::initializer_list<StopCondition> conditions) {
    StopCondition s;
    for (const StopCondition& c : conditions) {
      if (c.deadline_)
        s.deadline_ = s.deadline_ ? std::min(*s.deadline_, *c.deadline_) : *c.deadline_;
      s.max_iterations_ = std::min(s.max_iterations_, c.max_iterations_);
      for (const auto* f : c.cancel_) s.add_flag(f);
    }
    return s;
  }

  /// The same condition that also stops once `*flag` is true (set from another thread, e.g. by
  /// Planner::cancel()). The flag must outlive every copy. Flags add up: each one stops it.
  StopCondition with_cancel(const std::atomic<bool>* flag) const {
    StopCondition s = *this;
    s.add_flag(flag);
    return s;
  }
  /// A share of this budget: ends at the earlier of this deadline and `seconds` from now, with
  /// the same cancel flags and `iterations` of its own (none by default).
  StopCondition sub(double seconds,
                    std::size_t iterations = std::numeric_limits<std::size_t>::max()) const {
    StopCondition s;
    s.cancel_ = cancel_;
    const auto d = Clock::now() + to_duration(seconds);
    s.deadline_ = deadline_ ? std::min(*deadline_, d) : d;
    s.max_iterations_ = iterations;
    return s;
  }
  /// The same deadline and cancel flags, with `iterations` of its own.
  StopCondition with_iterations(std::size_t iterations) const {
    StopCondition s = *this;
    s.max_iterations_ = iterations;
    return s;
  }

  /// True when the search must stop after `iterations` steps. Reads the clock every 256 calls.
  bool should_stop(std::size_t iterations) const {
    if (iterations >= max_iterations_) return true;
    if (cancelled()) return true;
    if (deadline_ && (iterations & 255u) == 0) return Clock::now() >= *deadline_;
    return false;
  }
  /// The deadline has passed or the search was cancelled (reads the clock every call).
  bool expired() const { return cancelled() || deadline_passed(); }
  /// A cancel flag is set (cancellation, not a spent budget).
  bool cancelled() const {
    for (const auto* f : cancel_)
      if (f->load(std::memory_order_relaxed)) return true;
    return false;
  }
  /// The deadline has passed (cancellation aside).
  bool deadline_passed() const { return deadline_ && Clock::now() >= *deadline_; }
  std::size_t max_iterations() const { return max_iterations_; }
  /// Seconds left before the deadline (0 when past it); unset without a deadline.
  std::optional<double> remaining_seconds() const {
    if (!deadline_) return std::nullopt;
    return std::max(0.0, std::chrono::duration<double>(*deadline_ - Clock::now()).count());
  }

 private:
  StopCondition() = default;
  static Clock::duration to_duration(double seconds) {
    // Clamp so that huge (or infinite) budgets do not overflow the clock's representation.
    const double s = std::clamp(seconds, 0.0, 1e9);
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
  void add_flag(const std::atomic<bool>* flag) {
    if (!flag) return;
    for (const auto* f : cancel_)
      if (f == flag) return;
    cancel_.push_back(flag);
  }
  std::optional<Clock::time_point> deadline_;
  std::size_t max_iterations_ = std::numeric_limits<std::size_t>::max();
  std::vector<const std::atomic<bool>*> cancel_;
};

}  // namespace scantour
