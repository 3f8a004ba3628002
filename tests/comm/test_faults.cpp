// The fault injector (comm/faults.hpp): seeded, and each fault does what the model says.
#include <gtest/gtest.h>

#include <vector>

#include "cotrans/comm/faults.hpp"

namespace cotrans {
namespace {

std::vector<int> sendAll(FaultyOutbox<int>& box, int n, double dt, double until) {
  std::vector<int> out;
  for (int k = 0; k < n; ++k) {
    box.send(k, k * dt);
    box.flush(k * dt, [&](int v) { out.push_back(v); });
  }
  box.flush(until, [&](int v) { out.push_back(v); });
  return out;
}

TEST(Faults, TheSameSeedInjectsTheSameFaults) {
  FaultModel f;
  f.seed = 42;
  f.drop = 0.2;
  f.duplicate = 0.1;
  f.reorder = 0.1;
  FaultyOutbox<int> a(f, 1), b(f, 1), c(f, 2);
  const auto ra = sendAll(a, 500, 0.1, 1e9);
  EXPECT_EQ(ra, sendAll(b, 500, 0.1, 1e9));
  EXPECT_NE(ra, sendAll(c, 500, 0.1, 1e9)) << "each sender draws its own stream";
}

TEST(Faults, DropRateIsTheProbability) {
  FaultModel f;
  f.drop = 0.2;
  FaultyOutbox<int> box(f, 0);
  const auto out = sendAll(box, 10000, 0.1, 1e9);
  EXPECT_EQ(box.counts().sent, 10000);
  EXPECT_EQ(box.counts().dropped, 10000 - static_cast<int>(out.size()));
  EXPECT_NEAR(box.counts().dropped / 10000.0, 0.2, 0.015);
}

TEST(Faults, DelayedMessagesLeaveWhenDueInOrder) {
  FaultModel f;
  f.delay_s = 0.03;
  FaultyOutbox<int> box(f, 0);
  std::vector<int> out;
  box.send(1, 0.0);
  box.send(2, 0.01);
  box.flush(0.029, [&](int v) { out.push_back(v); });
  EXPECT_TRUE(out.empty());
  box.flush(0.030, [&](int v) { out.push_back(v); });
  EXPECT_EQ(out, std::vector<int>({1}));
  box.flush(0.05, [&](int v) { out.push_back(v); });
  EXPECT_EQ(out, std::vector<int>({1, 2}));
  EXPECT_EQ(box.counts().delayed, 2);
}

TEST(Faults, ReorderedMessageLeavesBehindTheNextOneAndDuplicatesTwice) {
  FaultModel r;
  r.reorder = 1.0;  // every message would be held; one is held at a time
  FaultyOutbox<int> box(r, 0);
  std::vector<int> out;
  for (int k = 0; k < 4; ++k) box.send(k, 0.0);
  box.flush(0.0, [&](int v) { out.push_back(v); });
  EXPECT_EQ(out, std::vector<int>({1, 0, 3, 2}));
  FaultModel d;
  d.duplicate = 1.0;
  FaultyOutbox<int> dup(d, 0);
  out.clear();
  dup.send(7, 0.0);
  dup.flush(0.0, [&](int v) { out.push_back(v); });
  EXPECT_EQ(out, std::vector<int>({7, 7}));
  EXPECT_EQ(dup.takeCounts().duplicated, 1);
  EXPECT_EQ(dup.counts().duplicated, 0);
}

TEST(Faults, AHeldBackMessageIsNotKeptForever) {
  FaultModel r;
  r.reorder = 1.0;
  FaultyOutbox<int> box(r, 0);
  std::vector<int> out;
  box.send(5, 0.0);
  box.flush(0.1, [&](int v) { out.push_back(v); });
  EXPECT_TRUE(out.empty());
  box.flush(FaultyOutbox<int>::kMaxHoldBack, [&](int v) { out.push_back(v); });
  EXPECT_EQ(out, std::vector<int>({5}));
}

TEST(Faults, ValidateNamesTheField) {
  FaultModel f;
  f.drop = 1.5;
  EXPECT_THROW(f.validate(), std::invalid_argument);
  f.drop = 0.1;
  f.delay_s = -1;
  EXPECT_THROW(f.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace cotrans
