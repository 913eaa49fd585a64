// The split of the disks among threads: every disk in exactly one range, cuts on whole
// cache lines, and shares that move towards the threads' speeds.
#include "core/work_split.hpp"

#include <gtest/gtest.h>

namespace mdem {
namespace {

void expect_cover(const WorkSplit &s, std::size_t n) {
    EXPECT_EQ(s.begin(0), 0U);
    EXPECT_EQ(s.end(s.threads() - 1), n);
    for (int t = 0; t < s.threads(); ++t) {
        EXPECT_LE(s.begin(t), s.end(t));
        if (t + 1 < s.threads()) {
            EXPECT_EQ(s.end(t), s.begin(t + 1));
            EXPECT_EQ(s.end(t) % WorkSplit::grain, 0U) << "cut " << t;
        }
    }
}

TEST(WorkSplit, StartsEqualAndCoversEveryDisk) {
    WorkSplit s;
    s.prepare(1003, 3);
    expect_cover(s, 1003);
    EXPECT_EQ(s.begin(1), 328U); // a third of 1003, down to a multiple of 8
    EXPECT_EQ(s.begin(2), 664U);
    s.prepare(5, 4); // fewer disks than threads: empty ranges, still a cover
    expect_cover(s, 5);
    s.prepare(100, 1);
    expect_cover(s, 100);
    s.rebalance(); // nothing to balance
    EXPECT_EQ(s.end(0), 100U);
}

TEST(WorkSplit, SharesFollowTheThreadsSpeeds) {
    // Thread 1 is twice as fast as thread 0 per disk: the split converges to 1/3, 2/3.
    WorkSplit s;
    const std::size_t n = 30000;
    s.prepare(n, 2);
    for (int step = 0; step < 60; ++step) {
        const auto n0 = static_cast<double>(s.end(0) - s.begin(0));
        const auto n1 = static_cast<double>(s.end(1) - s.begin(1));
        s.record(0, 2.0e-9 * n0);
        s.record(1, 1.0e-9 * n1);
        s.rebalance();
        expect_cover(s, n);
    }
    EXPECT_NEAR(s.share(0), 1.0 / 3.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(s.begin(1)), n / 3.0, WorkSplit::grain);
    // The same n and thread count keep what was learnt; another count starts equal.
    s.prepare(n, 2);
    EXPECT_NEAR(s.share(0), 1.0 / 3.0, 1e-3);
    s.prepare(n, 3);
    EXPECT_DOUBLE_EQ(s.share(0), 1.0 / 3.0);
    EXPECT_EQ(s.begin(1), 10000U);
}

TEST(WorkSplit, AStepWithoutTimesChangesNothingAndNoThreadStarves) {
    WorkSplit s;
    s.prepare(8000, 2);
    s.record(0, 1.0);
    s.record(1, 0.0); // not measured
    s.rebalance();
    EXPECT_DOUBLE_EQ(s.share(0), 0.5);
    // A thread a thousand times slower keeps at least an eighth of an equal share.
    for (int step = 0; step < 100; ++step) {
        s.record(0, 1.0e3 * static_cast<double>(s.end(0) - s.begin(0)) + 1.0);
        s.record(1, 1.0 * static_cast<double>(s.end(1) - s.begin(1)));
        s.rebalance();
    }
    EXPECT_GE(s.share(0), 0.125 / 2.0 - 1e-12);
    EXPECT_GT(s.end(0), 0U);
}

} // namespace
} // namespace mdem
