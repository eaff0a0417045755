// The progress line's arithmetic: progress on a log scale of the unshot fraction, and the time
// left from the measured convergence rate.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "solve/progressive.h"

TEST(Progress, LogScalePercent) {
  // u falls from 1 to the tolerance: halfway in log is sqrt(tolerance).
  EXPECT_DOUBLE_EQ(rad::logProgressPercent(1.0, 1e-3), 0.0);
  EXPECT_NEAR(rad::logProgressPercent(std::sqrt(1e-3), 1e-3), 50.0, 1e-9);
  EXPECT_NEAR(rad::logProgressPercent(1e-2, 1e-4), 50.0, 1e-9);
  EXPECT_DOUBLE_EQ(rad::logProgressPercent(1e-5, 1e-3), 100.0);  // past the tolerance
  EXPECT_DOUBLE_EQ(rad::logProgressPercent(2.0, 1e-3), 0.0);     // never negative
}

TEST(Progress, RemainingSecondsFromAnExponentialDecay) {
  // u = exp(-k t) exactly: the estimate is (ln tol - ln u) / -k, to rounding (1e-9 s).
  const double k = 0.7, tolerance = 1e-4;
  std::vector<rad::Progress> samples;
  EXPECT_LT(rad::remainingSeconds(samples, tolerance), 0.0) << "no sample: unknown";
  for (int i = 0; i <= 40; ++i) {
    rad::Progress p;
    p.seconds = 0.1 * i;
    p.unshotFraction = std::exp(-k * p.seconds);
    samples.push_back(p);
  }
  const double t = samples.back().seconds;
  EXPECT_NEAR(rad::remainingSeconds(samples, tolerance), (-std::log(tolerance) - k * t) / k, 1e-9);
  // A stall (no decrease) gives no estimate; reaching the tolerance gives 0.
  for (auto& p : samples) p.unshotFraction = 0.5;
  EXPECT_LT(rad::remainingSeconds(samples, tolerance), 0.0);
  samples.back().unshotFraction = 1e-5;
  EXPECT_EQ(rad::remainingSeconds(samples, tolerance), 0.0);
}
