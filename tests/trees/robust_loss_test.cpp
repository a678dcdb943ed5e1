// The robust losses by name: quadratic below the scale, damped above it.
#include "forestinv/trees/robust_loss.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"

namespace forestinv::trees {
namespace {

TEST(RobustLossTest, ByName) {
  EXPECT_EQ(MakeRobustLoss("none", 0.01), nullptr);
  for (const char* name : {"huber", "cauchy"}) {
    const auto loss = MakeRobustLoss(name, 0.01);
    ASSERT_NE(loss, nullptr) << name;
    double small[3], large[3];
    loss->Evaluate(1e-8, small);                 // s = residual², (1e-4 m)²
    loss->Evaluate(1e-2, large);                 // (0.1 m)², ten times the scale
    EXPECT_NEAR(small[0], 1e-8, 1e-11) << name;  // ρ(s) ≈ s: least squares for the noise
    EXPECT_LT(large[0], 0.5 * 1e-2) << name;     // far less than s for an outlier
  }
  EXPECT_THROW(MakeRobustLoss("tukey", 0.01), Error);
}

}  // namespace
}  // namespace forestinv::trees
