#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

#include "scantour/core/geometry.hpp"
#include "scantour/core/input_file.hpp"
#include "scantour/core/random.hpp"
#include "scantour/core/status.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/core/text.hpp"

namespace scantour {
namespace {

TEST(SafeText, KeepsValidUtf8AndEscapesEveryOtherByte) {
  // Valid text of 1 to 4 bytes a character, tab and newline: kept as it is.
  for (const std::string ok :
       {"", "plain ascii", "caf\xC3\xA9", "\xE2\x82\xAC 5", "\xF0\x9F\x9A\x97", "tab\tand\nnewline",
        "\xEF\xBF\xBD", "\xF4\x8F\xBF\xBF"}) {
    EXPECT_TRUE(is_safe_text(ok)) << ok;
    EXPECT_EQ(safe_text(ok), ok);
  }
  // Latin-1, a lone continuation byte, a truncated sequence, an overlong form, a surrogate,
  // beyond U+10FFFF, bytes that never occur (C0, F5..FF), control characters and DEL.
  const std::pair<std::string, std::string> cases[] = {
      {"caf\xE9", "caf\\xE9"},
      {"\x80x", "\\x80x"},
      {"ab\xE2\x82", "ab\\xE2\\x82"},
      {"\xC0\xAF", "\\xC0\\xAF"},
      {"\xE0\x80\xAF", "\\xE0\\x80\\xAF"},
      {"\xED\xA0\x80", "\\xED\\xA0\\x80"},
      {"\xF4\x90\x80\x80", "\\xF4\\x90\\x80\\x80"},
      {"\xFF\xFE", "\\xFF\\xFE"},
      {std::string("nul\0byte", 8), "nul\\x00byte"},
      {"bell\a, cr\r, esc\x1B[2J, del\x7F", "bell\\x07, cr\\x0D, esc\\x1B[2J, del\\x7F"},
      {"\xE9\xC3\xA9", "\\xE9\xC3\xA9"},  // a bad byte before a good character
  };
  for (const auto& [in, want] : cases) {
    EXPECT_FALSE(is_safe_text(in)) << want;
    const std::string got = safe_text(in);
    EXPECT_EQ(got, want);
    EXPECT_TRUE(is_safe_text(got)) << got;
  }
}

TEST(SafeText, EveryByteStringBecomesSafeText) {
  // All 256 single bytes and all 65,536 byte pairs: the result is always safe and keeps the
  // input whenever that was safe.
  for (int a = 0; a < 256; ++a)
    for (int b = -1; b < 256; ++b) {
      std::string s(1, static_cast<char>(a));
      if (b >= 0) s += static_cast<char>(b);
      const std::string t = safe_text(s);
      ASSERT_TRUE(is_safe_text(t)) << a << " " << b;
      if (is_safe_text(s)) {
        ASSERT_EQ(t, s);
      }
    }
}

TEST(Rng, SameSeedSameSequenceAndSeedsDiffer) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    differs = differs || x != c.next_u64();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, UniformAndNormalMoments) {
  Rng r(7);
  constexpr int kN = 200000;
  double sum = 0, sum2 = 0, nsum = 0, nsum2 = 0;
  for (int i = 0; i < kN; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    const double n = r.normal();
    nsum += n;
    nsum2 += n * n;
  }
  EXPECT_NEAR(sum / kN, 0.5, 0.005);
  EXPECT_NEAR(sum2 / kN - 0.25, 1.0 / 12.0, 0.003);
  EXPECT_NEAR(nsum / kN, 0.0, 0.01);
  EXPECT_NEAR(nsum2 / kN, 1.0, 0.01);
}

TEST(Rng, BelowCoversRangeWithoutBias) {
  Rng r(3);
  std::vector<int> hist(7, 0);
  for (int i = 0; i < 70000; ++i) ++hist[r.below(7)];
  for (int h : hist) EXPECT_NEAR(h, 10000, 400);
}

TEST(Geometry, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.5), 0.5, 1e-15);
  EXPECT_NEAR(wrap_angle(-0.5 - 4 * std::numbers::pi), -0.5, 1e-12);
}

TEST(Geometry, UnitVectorIsADirectionAtAnyScale) {
  // Issue 28: [1e308, 1e308, 0] overflowed its length (every incidence became pi/2), while
  // [1e-154, 1e-154, 0] was refused as too short.
  const Vec3d want = Vec3d(1, 1, 0).normalized();
  for (double s : {1.0, 1e308, 1e-154, 4.9e-324, -1e200}) {
    const auto u = unit_vector(Vec3d(s, s, 0));
    ASSERT_TRUE(u) << s;
    EXPECT_NEAR((*u - (s > 0 ? want : Vec3d(-want))).norm(), 0.0, 1e-15) << s;
  }
  // An ordinary vector: bit for bit Eigen's normalized().
  const Vec3d v(0.3, -2.0, 7.0);
  EXPECT_EQ(*unit_vector(v), v.normalized());
  EXPECT_FALSE(unit_vector(Vec3d::Zero()));
  EXPECT_FALSE(unit_vector(Vec3d(1, std::nan(""), 0)));
  EXPECT_FALSE(unit_vector(Vec3d(INFINITY, 0, 0)));
}

TEST(Geometry, BoxExtendContains) {
  Box3d b;
  EXPECT_TRUE(b.empty());
  b.extend(Vec3d(1, 2, 3));
  b.extend(Vec3d(-1, 5, 0));
  EXPECT_FALSE(b.empty());
  EXPECT_TRUE(b.contains(Vec3d(0, 3, 1)));
  EXPECT_FALSE(b.contains(Vec3d(0, 6, 1)));
  EXPECT_EQ(b.size(), Vec3d(2, 3, 3));
}

TEST(Status, ResultCarriesValueOrError) {
  Result<int> good(5);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 5);
  Result<int> bad(Status::Invalid("x.pcd: broken"));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(bad.status().with_context("loading").message(), "loading: x.pcd: broken");
  const Status c = Status::Cancelled("cancelled in the tour stage");
  EXPECT_EQ(c.code(), StatusCode::kCancelled);
  EXPECT_TRUE(c.cancelled());
  EXPECT_FALSE(bad.status().cancelled());
  EXPECT_STREQ(to_string(StatusCode::kCancelled), "cancelled");
}

TEST(StopCondition, AnyOfStopsWhenTheFirstOfItsConditionsWould) {
  std::atomic<bool> a{false}, b{false};
  const StopCondition never = StopCondition::never();
  const StopCondition slow = StopCondition::after_seconds(3600).with_cancel(&a);
  const StopCondition counted = StopCondition::after_iterations(100).with_cancel(&b);
  const StopCondition both = StopCondition::any_of({slow, counted});
  // The smaller iteration budget, the earlier deadline.
  EXPECT_EQ(both.max_iterations(), 100u);
  EXPECT_FALSE(both.should_stop(99));
  EXPECT_TRUE(both.should_stop(100));
  ASSERT_TRUE(both.remaining_seconds().has_value());
  EXPECT_GT(*both.remaining_seconds(), 3000.0);
  EXPECT_FALSE(both.expired());
  // Each cancel flag stops it (and only the conditions that hold the flag).
  b.store(true);
  EXPECT_TRUE(both.cancelled());
  EXPECT_TRUE(both.should_stop(1));
  EXPECT_TRUE(both.expired());
  EXPECT_FALSE(slow.cancelled());
  b.store(false);
  a.store(true);
  EXPECT_TRUE(both.cancelled());
  EXPECT_FALSE(counted.cancelled());
  a.store(false);
  // A passed deadline stops it, and is not a cancel.
  const StopCondition past = StopCondition::any_of({counted, StopCondition::after_seconds(0)});
  EXPECT_TRUE(past.expired());
  EXPECT_TRUE(past.deadline_passed());
  EXPECT_FALSE(past.cancelled());
  EXPECT_EQ(past.max_iterations(), 100u);
  // Nothing, and never, stop nothing; a sub() keeps every flag.
  EXPECT_FALSE(StopCondition::any_of({}).should_stop(1u << 20));
  EXPECT_FALSE(StopCondition::any_of({never, never}).remaining_seconds().has_value());
  const StopCondition share = both.sub(10.0);
  EXPECT_LE(*share.remaining_seconds(), 10.0);
  a.store(true);
  EXPECT_TRUE(share.cancelled());
  // with_cancel adds a flag: both stop it.
  std::atomic<bool> c{false};
  const StopCondition two = slow.with_cancel(&c);
  a.store(false);
  EXPECT_FALSE(two.cancelled());
  c.store(true);
  EXPECT_TRUE(two.cancelled());
}

}  // namespace
}  // namespace scantour

#include "scantour/core/visibility_matrix.hpp"

namespace scantour {
namespace {

// Viewpoints: 0 sees {A, B}, 1 sees {A, C}, 2 sees {A}, 3 sees {C}.
VisibilityMatrix small_matrix() {
  return VisibilityMatrix(
      3, {{PoiId(0), PoiId(1)}, {PoiId(0), PoiId(2)}, {PoiId(0)}, {PoiId(2), PoiId(2)}});
}

TEST(VisibilityMatrix, RowsColumnsAndWeights) {
  const VisibilityMatrix m = small_matrix();
  EXPECT_EQ(m.num_viewpoints(), 4u);
  EXPECT_EQ(m.num_pois(), 3u);
  EXPECT_EQ(m.nonzeros(), 6u);  // the duplicate in row 3 is dropped
  EXPECT_TRUE(m.sees(ViewpointId(1), PoiId(2)));
  EXPECT_FALSE(m.sees(ViewpointId(2), PoiId(1)));
  EXPECT_EQ(m.column(PoiId(0)).size(), 3u);
  EXPECT_EQ(m.weights(), (std::vector<int>{2, 2, 1, 1}));
}

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

TEST(InputFile, OnlyARegularFileIsAccepted) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("scantour-input-file-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "x.pcd");
  std::ofstream(dir / "ok.yaml") << "format: x\n";
  ASSERT_EQ(::mkfifo((dir / "f.pcd").c_str(), 0600), 0);
  auto msg = [](const fs::path& p) { return check_input_file(p.string(), "scan").message(); };
  EXPECT_TRUE(check_input_file((dir / "ok.yaml").string()).ok());
  auto bytes = read_input_file((dir / "ok.yaml").string());
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(*bytes, "format: x\n");
  EXPECT_NE(msg(dir / "x.pcd").find("is a folder"), std::string::npos) << msg(dir / "x.pcd");
  EXPECT_NE(msg(dir / "f.pcd").find("FIFO"), std::string::npos) << msg(dir / "f.pcd");
  EXPECT_NE(msg(dir / "missing.pcd").find("no such file"), std::string::npos);
  EXPECT_NE(msg(dir / "ok.yaml" / "x").find("cannot open"), std::string::npos)
      << msg(dir / "ok.yaml" / "x");
  EXPECT_FALSE(check_input_file("").ok());
  // Each message starts with the path, and each is an I/O error.
  for (const char* n : {"x.pcd", "f.pcd", "missing.pcd"}) {
    const Status s = check_input_file((dir / n).string());
    EXPECT_EQ(s.code(), StatusCode::kIoError);
    EXPECT_EQ(s.message().rfind((dir / n).string() + ": ", 0), 0u) << s.message();
  }
  EXPECT_FALSE(read_input_file((dir / "f.pcd").string()).ok());  // and no hang
  fs::remove_all(dir);
}

}  // namespace
}  // namespace scantour

#include <atomic>
#include <stdexcept>
#include <thread>

#include "scantour/core/parallel.hpp"

namespace scantour {
namespace {

TEST(ParallelFor, EveryIndexExactlyOnceOnEveryWorkerCount) {
  for (const std::size_t count : {0u, 1u, 2u, 7u, 1000u}) {
    for (const int threads : {1, 2, 3, 8, 64}) {
      std::vector<std::atomic<int>> runs(count);
      const std::size_t workers = parallel_workers(count, threads);
      EXPECT_EQ(workers, std::max<std::size_t>(1, std::min<std::size_t>(count, threads)));
      std::vector<std::atomic<int>> by_worker(workers);
      parallel_for(count, threads, [&](std::size_t i, std::size_t w) {
        ASSERT_LT(w, workers);
        ++runs[i];
        ++by_worker[w];
      });
      for (std::size_t i = 0; i < count; ++i)
        EXPECT_EQ(runs[i].load(), 1) << "index " << i << " of " << count << ", threads " << threads;
      int total = 0;
      for (const auto& b : by_worker) total += b.load();
      EXPECT_EQ(total, static_cast<int>(count));
    }
  }
}

TEST(ParallelFor, OneAndManyThreadsGiveTheSameResult) {
  // Per-index slots filled from per-worker scratch (cleared for each index), as viewpoints.cpp
  // does: the result must not depend on the thread count or on which worker ran an index.
  const std::size_t n = 500;
  auto run = [&](int threads) {
    std::vector<std::vector<std::uint64_t>> scratch(parallel_workers(n, threads));
    std::vector<std::uint64_t> out(n);
    parallel_for(n, threads, [&](std::size_t i, std::size_t w) {
      auto& s = scratch[w];
      s.clear();
      std::uint64_t x = i * 0x9E3779B97F4A7C15ULL + 1;
      for (int k = 0; k < 50; ++k) {
        x ^= x >> 31;
        x *= 0xBF58476D1CE4E5B9ULL;
        s.push_back(x);
      }
      std::uint64_t h = 0;
      for (auto v : s) h = h * 31 + v;
      out[i] = h;
    });
    return out;
  };
  const auto one = run(1);
  EXPECT_EQ(run(2), one);
  EXPECT_EQ(run(7), one);
  // The body taking only the index.
  std::vector<std::size_t> sq(n);
  parallel_for(n, 4, [&](std::size_t i) { sq[i] = i * i; });
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(sq[i], i * i);
}

TEST(ParallelFor, RethrowsTheExceptionOfTheSmallestIndexThatThrew) {
  // Indices 37, 90 and 400 throw: a plain loop would throw 37's, and so must every thread count,
  // after all workers have stopped (no body runs after parallel_for returns).
  for (const int threads : {1, 2, 4, 16}) {
    std::atomic<int> running{0};
    std::atomic<std::size_t> done{0};
    try {
      parallel_for(1000, threads, [&](std::size_t i) {
        ++running;
        if (i == 37 || i == 90 || i == 400) {
          --running;
          throw std::runtime_error("index " + std::to_string(i));
        }
        std::this_thread::yield();
        ++done;
        --running;
      });
      ADD_FAILURE() << "no exception with " << threads << " threads";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "index 37") << threads << " threads";
    }
    EXPECT_EQ(running.load(), 0);
    EXPECT_GE(done.load(), 37u);  // every index below 37 ran
    EXPECT_LT(done.load(), 1000u);
  }
}

TEST(ParallelFor, TheBodyIsCalledInPlaceNotCopied) {
  struct Body {
    int* copies;
    std::vector<std::atomic<int>>* runs;
    Body(int* c, std::vector<std::atomic<int>>* r) : copies(c), runs(r) {}
    Body(const Body& o) : copies(o.copies), runs(o.runs) { ++*copies; }
    void operator()(std::size_t i, std::size_t) const { ++(*runs)[i]; }
  };
  int copies = 0;
  std::vector<std::atomic<int>> runs(64);
  Body body(&copies, &runs);
  parallel_for(runs.size(), 1, body);
  parallel_for(runs.size(), 3, body);
  EXPECT_EQ(copies, 0);
  for (const auto& r : runs) EXPECT_EQ(r.load(), 2);
}

TEST(ParallelFor, RejectsFewerThanOneThread) {
  EXPECT_THROW(parallel_workers(10, 0), std::invalid_argument);
  bool ran = false;
  EXPECT_THROW(parallel_for(10, -1, [&](std::size_t) { ran = true; }), std::invalid_argument);
  EXPECT_FALSE(ran);
}

}  // namespace
}  // namespace scantour

#include "scantour/core/paced_loop.hpp"

// A paced loop runs every item when it may, and stops after its first chunk when the time is
// gone: the status says how long the whole would take and how far it got.
TEST(PacedParallelFor, RunsEverythingInTimeAndStopsEarlyWhenTheRestCannotFit) {
  using scantour::paced_parallel_for;
  using scantour::Status;
  using scantour::StopCondition;
  for (int threads : {1, 2}) {
    std::vector<std::atomic<int>> runs(1000);
    auto body = [&](std::size_t i, std::size_t) { ++runs[i]; };
    const StopCondition wide = StopCondition::after_seconds(3600);
    ASSERT_TRUE(paced_parallel_for(1000, threads, &wide, "a step", "item", body).ok());
    ASSERT_TRUE(paced_parallel_for(1000, threads, nullptr, "a step", "item", body).ok());
    for (const auto& r : runs) ASSERT_EQ(r.load(), 2);

    std::vector<std::atomic<int>> cut(1000);
    const StopCondition gone = StopCondition::after_seconds(0);
    const Status s = paced_parallel_for(1000, threads, &gone, "a step", "item",
                                        [&](std::size_t i, std::size_t) { ++cut[i]; });
    ASSERT_TRUE(s.budget_spent()) << s.message();
    const std::size_t first = 16 * static_cast<std::size_t>(threads);  // max(16 a worker, 1%)
    for (std::size_t i = 0; i < cut.size(); ++i) EXPECT_EQ(cut[i].load(), i < first ? 1 : 0) << i;
    EXPECT_NE(s.message().find("in a step: it needs about"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("for 1000 items"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("for the first " + std::to_string(first) + ")"), std::string::npos)
        << s.message();
  }
}
