// Gate calibration, rejection and loss of track with exact thresholds.
#include "rrr/stream/outlier_gate.h"

#include <gtest/gtest.h>

namespace rrr {
namespace {

TEST(OutlierGate, CalibratesThenRejects) {
  OutlierGate gate{GateOptions()};  // N_cal 3, tau_out 0.15, N_rej 3
  EXPECT_TRUE(gate.Evaluate(2.0).calibrating);
  EXPECT_TRUE(gate.Evaluate(0.01).calibrating);  // calibration frames are always accepted
  EXPECT_TRUE(gate.Evaluate(2.99).calibrating);
  EXPECT_DOUBLE_EQ(gate.baseline(), 5.0 / 3.0);
  const double threshold = 0.15 * 5.0 / 3.0;  // 0.25
  GateVerdict v = gate.Evaluate(0.2499);
  EXPECT_TRUE(v.rejected);
  EXPECT_DOUBLE_EQ(v.threshold, threshold);
  EXPECT_FALSE(gate.Evaluate(0.2501).rejected);  // and it clears the run of rejections
  EXPECT_TRUE(gate.Evaluate(0.1).rejected);
  EXPECT_FALSE(gate.Evaluate(0.1).loss_of_track);
  v = gate.Evaluate(0.1);
  EXPECT_TRUE(v.rejected);
  EXPECT_TRUE(v.loss_of_track);  // third in a row
  EXPECT_EQ(gate.consecutive_rejections(), 0);
}

TEST(OutlierGate, DisabledAcceptsEverything) {
  GateOptions o;
  o.enabled = false;
  OutlierGate gate(o);
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(gate.Evaluate(i == 5 ? 0.0 : 1.0).rejected);
}

}  // namespace
}  // namespace rrr
