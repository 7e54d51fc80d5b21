#include "infermod/base/deadline_progress.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "infermod/base/error.h"

using namespace infermod;

namespace {
struct Recorder : Progress {
  std::string last;
  bool cancel = false;
  void report(double, const std::string& message) override { last = message; }
  bool cancelled() override { return cancel; }
};
}  // namespace

TEST(DeadlineProgress, NoDeadlineOnlyForwards) {
  Recorder inner;
  DeadlineProgress p(inner, deadline_after(0.0));
  EXPECT_NO_THROW(p.step(0.5, "stage a"));
  EXPECT_EQ(inner.last, "stage a");
  EXPECT_EQ(p.last_message(), "stage a");
  inner.cancel = true;
  EXPECT_THROW(p.step(0.6, "stage b"), Cancelled);
  EXPECT_FALSE(p.expired());  // the user's cancel, not the clock
}

TEST(DeadlineProgress, APassedDeadlineCancelsAndSaysSo) {
  Recorder inner;
  DeadlineProgress p(inner, deadline_after(0.001));
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_THROW(p.step(0.1, "searching"), Cancelled);
  EXPECT_TRUE(p.expired());
  EXPECT_EQ(p.last_message(), "searching");
}

TEST(DeadlineProgress, AFarDeadlineDoesNotCancel) {
  Recorder inner;
  DeadlineProgress p(inner, deadline_after(3600.0));
  EXPECT_NO_THROW(p.step(0.1, "x"));
  EXPECT_FALSE(p.expired());
}

TEST(DeadlineProgress, BadLimitsAreErrors) {
  EXPECT_THROW(deadline_after(-1.0), Error);
  EXPECT_THROW(deadline_after(std::nan("")), Error);
  EXPECT_FALSE(deadline_after(0.0).has_value());
}
