// The tour layer's shared state: CoverageState (the paper's Algorithm 2).

#include <gtest/gtest.h>

#include <vector>

#include "scantour/core/visibility_matrix.hpp"
#include "scantour/tour/coverage_state.hpp"

namespace scantour {
namespace {

// Viewpoints: 0 sees {A, B}, 1 sees {A, C}, 2 sees {A}, 3 sees {C}.
VisibilityMatrix small_matrix() {
  return VisibilityMatrix(
      3, {{PoiId(0), PoiId(1)}, {PoiId(0), PoiId(2)}, {PoiId(0)}, {PoiId(2), PoiId(2)}});
}

TEST(CoverageState, ExactUpdateKeepsWeightsEqualToWhatIsLeft) {
  const VisibilityMatrix m = small_matrix();
  CoverageState s(m, CoverageState::Update::kExact);
  EXPECT_EQ(s.choose(ViewpointId(2)), 1);  // observes A
  EXPECT_EQ(s.weights(), (std::vector<int>{1, 1, 0, 1}));
  EXPECT_EQ(s.choose(ViewpointId(0)), 1);  // observes B (A again: no change for A's column)
  EXPECT_EQ(s.weights(), (std::vector<int>{0, 1, 0, 1}));
  EXPECT_EQ(s.total_weight(), 2);
  EXPECT_EQ(s.choose(ViewpointId(3)), 1);
  EXPECT_EQ(s.total_weight(), 0);
  EXPECT_EQ(s.num_observed(), 3u);
}

TEST(CoverageState, PaperUpdateSubtractsSeenColumnsAgain) {
  // The paper's Algorithm 2 subtracts A's column a second time when viewpoint 0 is chosen after
  // viewpoint 2: viewpoint 1 drops to 0 although C is still unobserved.
  const VisibilityMatrix m = small_matrix();
  CoverageState s(m, CoverageState::Update::kPaper);
  s.choose(ViewpointId(2));
  EXPECT_EQ(s.weights(), (std::vector<int>{1, 1, 0, 1}));
  s.choose(ViewpointId(0));
  EXPECT_EQ(s.weights(), (std::vector<int>{0, 0, 0, 1}));
  EXPECT_FALSE(s.observed(PoiId(2)));
}

}  // namespace
}  // namespace scantour
