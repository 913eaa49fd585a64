// The split of the disks among threads: every disk in exactly one range, cuts on whole
// cache lines, and shares that move towards the threads' speeds.
#include "core/chunk_queue.hpp"
#include "core/threads.hpp"
#include "core/work_split.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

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

// Runs the queue of `split` on its threads; thread `late` starts only once the others have
// taken every chunk they can (-1: none waits; nor does any when the runtime gives fewer
// threads than ranges, `full` then false, since a thread that runs two ranges would wait for
// itself). Returns how many times each disk was done, and each range's count of disks done
// through `done`.
std::vector<int> hand_out(ChunkQueue &q, const WorkSplit &split, std::size_t n, int late,
                          std::vector<std::size_t> &done, bool &full) {
    std::vector<std::atomic<int>> times(n);
    const auto t = static_cast<std::size_t>(split.threads());
    done.assign(t, 0);
    std::atomic<std::size_t> finished{0};
    std::atomic<bool> whole{true};
    in_threads(split.threads(), [&] {
        if (static_cast<std::size_t>(team_size()) < t)
            whole = false;
#pragma omp barrier
        each_range(t, [&](std::size_t r) {
            if (static_cast<int>(r) == late && whole)
                while (finished.load() + 1 < t) {
                }
            done[r] = q.run(r, [&](std::size_t a, std::size_t b) {
                ASSERT_LE(a, b);
                ASSERT_LE(b, n);
                for (std::size_t i = a; i < b; ++i)
                    times[i].fetch_add(1);
            });
            finished.fetch_add(1);
        });
    });
    full = whole;
    std::vector<int> out(n);
    for (std::size_t i = 0; i < n; ++i)
        out[i] = times[i].load();
    return out;
}

TEST(ChunkQueue, HandsOutEveryDiskOnceAndALateThreadsChunksToTheOthers) {
    const std::size_t n = 20003;
    for (const int threads : {2, 3}) {
        WorkSplit split;
        split.prepare(n, threads);
        ChunkQueue q;
        const std::size_t chunk = ChunkQueue::chunk_for(n, threads);
        EXPECT_EQ(chunk % WorkSplit::grain, 0U);
        std::vector<std::size_t> done;
        bool full = true;
        // Nobody late: every disk once, whoever did it.
        q.reset(split, chunk);
        for (const int k : hand_out(q, split, n, -1, done, full))
            ASSERT_EQ(k, 1);
        std::size_t sum = 0;
        for (const std::size_t d : done)
            sum += d;
        EXPECT_EQ(sum, n);
        // Thread 0 late: the others took all of its range, and it finds nothing left.
        q.reset(split, chunk);
        for (const int k : hand_out(q, split, n, 0, done, full))
            ASSERT_EQ(k, 1);
        if (!full)
            GTEST_SKIP() << "the runtime gave fewer than " << threads << " threads";
        EXPECT_EQ(done[0], 0U) << threads;
        const std::size_t chunks0 = (split.end(0) + chunk - 1) / chunk;
        // (With three, the two on time may also take chunks of each other's.)
        if (threads == 2)
            EXPECT_EQ(q.stolen(), chunks0);
        else
            EXPECT_GE(q.stolen(), chunks0);
        // The same queue again: it starts afresh at each reset.
        q.reset(split, chunk);
        for (const int k : hand_out(q, split, n, -1, done, full))
            ASSERT_EQ(k, 1);
    }
}

TEST(ChunkQueue, OneRangeIsOneChunkAndChunksStayWithinBounds) {
    WorkSplit split;
    split.prepare(777, 1);
    ChunkQueue q;
    q.reset(split, 64);
    std::vector<std::pair<std::size_t, std::size_t>> got;
    EXPECT_EQ(q.run(0, [&](std::size_t a, std::size_t b) { got.emplace_back(a, b); }), 777U);
    EXPECT_EQ(got, (std::vector<std::pair<std::size_t, std::size_t>>{{0, 777}}));
    EXPECT_EQ(q.stolen(), 0U);
    // Between 64 and 1024 disks, about 32 a thread's range.
    EXPECT_EQ(ChunkQueue::chunk_for(1000, 2), 64U);
    EXPECT_EQ(ChunkQueue::chunk_for(20000, 2), 312U);
    EXPECT_EQ(ChunkQueue::chunk_for(10000000, 2), 1024U);
    // No disks: no chunk.
    split.prepare(0, 2);
    q.reset(split, 64);
    EXPECT_EQ(q.run(0, [](std::size_t, std::size_t) { FAIL(); }), 0U);
}

} // namespace
} // namespace mdem
