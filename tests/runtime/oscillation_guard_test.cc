#include "ariadne/planning/oscillation_guard.h"

#include <gtest/gtest.h>

namespace ariadne {
namespace {

constexpr Point kA{10, 10}, kB{20, 10}, kC{30, 10};

TEST(OscillationGuardTest, BackAndForthWithoutNewInformationClosesACycle) {
  planning::OscillationGuard guard;
  guard.Observe(kA, 50);
  EXPECT_FALSE(guard.ClosesEmptyCycle(kB));  // B was never visited.
  guard.Observe(kB, 50);
  EXPECT_TRUE(guard.ClosesEmptyCycle(kA));   // A-B-A with the utility unchanged.
  EXPECT_FALSE(guard.ClosesEmptyCycle(kC));
}

TEST(OscillationGuardTest, ReturningAfterLearningSomethingIsNoCycle) {
  planning::OscillationGuard guard;
  guard.Observe(kA, 50);
  guard.Observe(kB, 42);  // B saw frontiers: backtracking out of a dead end is fine.
  EXPECT_FALSE(guard.ClosesEmptyCycle(kA));
}

TEST(OscillationGuardTest, LooksBackOnlyWindowDecisions) {
  planning::OscillationGuard guard(3);
  guard.Observe(kA, 50);
  guard.Observe(kB, 50);
  guard.Observe(kC, 50);
  EXPECT_TRUE(guard.ClosesEmptyCycle(kA));  // 2 decisions back.
  guard.Observe(kB, 50);
  EXPECT_TRUE(guard.ClosesEmptyCycle(kA));  // 3 back: still inside the window.
  guard.Observe(kC, 50);
  EXPECT_FALSE(guard.ClosesEmptyCycle(kA));  // 4 back: forgotten.
}

TEST(OscillationGuardTest, FallbackLastsUntilTheUtilityChanges) {
  planning::OscillationGuard guard;
  guard.Observe(kA, 50);
  guard.Observe(kB, 50);
  ASSERT_TRUE(guard.ClosesEmptyCycle(kA));
  guard.EnterFallback();
  EXPECT_TRUE(guard.in_fallback());
  guard.Observe(kC, 50);
  EXPECT_TRUE(guard.in_fallback());
  guard.Observe(kB, 45);
  EXPECT_FALSE(guard.in_fallback());
  EXPECT_EQ(guard.fallback_entries(), 1);
  EXPECT_EQ(guard.fallback_decisions(), 2);
  guard.Reset();
  EXPECT_EQ(guard.fallback_entries(), 0);
  EXPECT_FALSE(guard.ClosesEmptyCycle(kB));
}

}  // namespace
}  // namespace ariadne
