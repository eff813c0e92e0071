#pragma once
// When a search must stop: a deadline and/or an iteration budget, passed in by the caller (in the
// manner of OMPL's PlannerTerminationCondition). Nothing in scantour searches without one.

#include <chrono>
#include <cstddef>
#include <limits>
#include <optional>

namespace scantour {

class StopCondition {
 public:
  using Clock = std::chrono::steady_clock;

  /// Stop after `seconds` of wall time from now.
  static StopCondition after_seconds(double seconds) {
    StopCondition s;
    s.deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(seconds));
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

  /// True when the search must stop after `iterations` steps. Reads the clock every 256 calls.
  bool should_stop(std::size_t iterations) const {
    if (iterations >= max_iterations_) return true;
    if (deadline_ && (iterations & 255u) == 0) return Clock::now() >= *deadline_;
    return false;
  }
  bool expired() const { return deadline_ && Clock::now() >= *deadline_; }
  std::size_t max_iterations() const { return max_iterations_; }

 private:
  StopCondition() = default;
  std::optional<Clock::time_point> deadline_;
  std::size_t max_iterations_ = std::numeric_limits<std::size_t>::max();
};

}  // namespace scantour
