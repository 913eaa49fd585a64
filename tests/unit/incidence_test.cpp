// The incidence table against its definition: for each disk, the pairs it takes part in, in
// increasing pair index, with its side in each; the same for any number of threads.
#include "core/incidence.hpp"
#include "core/threads.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

namespace mdem {
namespace {

using Entry = std::pair<std::uint32_t, std::uint32_t>; // pair k, side s

std::vector<std::vector<Entry>> read_table(const Incidence &inc, std::size_t n) {
    std::vector<std::vector<Entry>> out(n);
    const std::vector<double> zeros(1 << 20, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        double fx = 0.0, fz = 0.0;
        inc.add_forces(i, zeros.data(), zeros.data(), fx, fz,
                       [&](std::uint32_t k, std::uint32_t s) { out[i].emplace_back(k, s); });
    }
    return out;
}

using Pairs = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

// The padded lists of the same pairs: each disk's entries as in the table, then pair `count`
// (side 0) up to the width; and the same sums, bit for bit, as add_forces, from +0.0.
void expect_padded(std::size_t n, const Pairs &pairs, const std::vector<std::size_t> *cuts,
                   const Incidence &plain, const std::vector<std::vector<Entry>> &expected) {
    const std::size_t count = pairs.size(), width = Incidence::padded_width;
    Incidence inc;
    inc.build(
        n, count, [&](std::size_t k) { return pairs[k].first; },
        [&](std::size_t k) { return pairs[k].second; }, cuts, true);
    ASSERT_TRUE(inc.padded());
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> fx_slots(count + 1), fz_slots(count + 1);
    for (std::size_t k = 0; k < count; ++k) {
        fx_slots[k] = u(rng);
        // Zeros, as a pair that does not touch, and -0.0, which a force component can be.
        fz_slots[k] = k % 5 == 0 ? 0.0 : k % 7 == 0 ? -0.0 : u(rng);
    }
    fx_slots[count] = fz_slots[count] = 0.0; // the padding's slot
    std::size_t over = 0;
    for (std::size_t i = 0; i < n; ++i) {
        std::vector<Entry> got;
        double fx = 0.0, fz = 0.0, ax = 0.0, az = 0.0;
        inc.add_forces_padded(
            i, fx_slots.data(), fz_slots.data(), fx, fz,
            [&](std::uint32_t k, std::uint32_t side) { got.emplace_back(k, side); });
        plain.add_forces(i, fx_slots.data(), fz_slots.data(), ax, az,
                         [](std::uint32_t, std::uint32_t) {});
        std::vector<Entry> want = expected[i];
        for (std::size_t m = want.size(); m < width; ++m)
            want.emplace_back(static_cast<std::uint32_t>(count), 0U);
        over += expected[i].size() > width ? 1 : 0;
        ASSERT_EQ(got, want) << "disk " << i;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(fx), std::bit_cast<std::uint64_t>(ax)) << i;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(fz), std::bit_cast<std::uint64_t>(az)) << i;
    }
    EXPECT_GT(over, 0U); // some disks have more pairs than the width
}

// The table of `pairs` (sorted by (i, j), i < j < n) on 1, 2, 3 and 5 threads against its
// definition, and each disk's first pair against a search of the list; with `cuts`, built
// on those ranges of pairs (on as many threads as there are, or fewer).
void expect_table(std::size_t n, const Pairs &pairs,
                  const std::vector<std::size_t> *cuts = nullptr) {
    ASSERT_GT(pairs.size(), 4096U); // enough for the threaded build
    std::vector<std::vector<Entry>> expected(n);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        expected[pairs[k].first].emplace_back(static_cast<std::uint32_t>(k), 0U);
        expected[pairs[k].second].emplace_back(static_cast<std::uint32_t>(k), 1U);
    }
    for (auto &e : expected)
        std::sort(e.begin(), e.end());
    for (int threads : {1, 2, 3, 5}) {
        set_thread_count(threads);
        Incidence inc;
        inc.build(
            n, pairs.size(), [&](std::size_t k) { return pairs[k].first; },
            [&](std::size_t k) { return pairs[k].second; }, cuts);
        EXPECT_TRUE(inc.built_for(n));
        EXPECT_FALSE(inc.padded());
        EXPECT_EQ(read_table(inc, n), expected) << threads << " threads";
        expect_padded(n, pairs, cuts, inc, expected);
        // The first pair of each disk or after (disks without pairs among them, and n).
        for (std::size_t i = 0; i <= n; ++i) {
            const auto first =
                std::lower_bound(pairs.begin(), pairs.end(), i,
                                 [](const std::pair<std::uint32_t, std::uint32_t> &pr,
                                    std::size_t d) { return pr.first < d; });
            ASSERT_EQ(inc.first_pair_of(i), static_cast<std::size_t>(first - pairs.begin()))
                << i << ", " << threads << " threads";
        }
    }
    set_thread_count(0);
}

TEST(Incidence, ListsEachDisksPairsInOrderForAnyThreadCount) {
    // 9000 disks, pairs (i, j > i) among near indices, sorted by (i, j), as the lists are.
    const std::size_t n = 9000;
    std::mt19937 rng(7);
    Pairs pairs;
    for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t d = 1; d < 40 && i + d < n; ++d)
            if (rng() % 13 == 0)
                pairs.emplace_back(i, i + d);
    expect_table(n, pairs);
}

// Second disks far from the first, in other threads' ranges of disks: the floor's grains,
// stored after the soil, touched from every range; a few pairs across the whole list; and a
// stretch of disks that are no pair's first, so that a range of pairs may hold none of them.
TEST(Incidence, ListsPairsWhoseSecondDisksLieInOtherRangesForAnyThreadCount) {
    const std::size_t n = 9000, soil = 8000;
    std::mt19937 rng(11);
    Pairs pairs;
    for (std::uint32_t i = 0; i < soil; ++i) {
        if (i >= 3000 && i < 3500)
            continue; // no pairs of their own
        std::vector<std::uint32_t> js;
        for (std::uint32_t d = 1; d < 30; ++d)
            if (rng() % 11 == 0)
                js.push_back(i + d);
        if (i % 7 == 0)
            js.push_back(static_cast<std::uint32_t>(soil + rng() % (n - soil))); // a grain
        if (i % 97 == 0)
            js.push_back(static_cast<std::uint32_t>(i + 1 + rng() % (n - i - 1))); // anywhere
        std::sort(js.begin(), js.end());
        js.erase(std::unique(js.begin(), js.end()), js.end());
        for (const std::uint32_t j : js)
            pairs.emplace_back(i, j);
    }
    expect_table(n, pairs);
    // Given ranges of pairs: empty ones first, between and last (the neighbour list's parts
    // when a thread's disks are only the floor's grains, which have no pairs of their own),
    // one cut inside a disk's run, and more ranges than threads.
    const std::size_t m = pairs.size();
    std::size_t inside = m / 3;
    while (pairs[inside - 1].first != pairs[inside].first)
        ++inside;
    const std::vector<std::vector<std::size_t>> cuts = {
        {0, 0, m / 4, m / 4, m, m},
        {0, m / 2, m, m, m},
        {0, inside, m},
        {0, m / 7, 2 * m / 7, 3 * m / 7, 4 * m / 7, 5 * m / 7, 6 * m / 7, m - 1, m},
        {0, m / 2, m / 3, m}, // not in order: refused, equal ranges instead
        {0, m / 2, m + 5},    // not ending at the count: likewise
    };
    for (const auto &c : cuts)
        expect_table(n, pairs, &c);
}

// Padded lists for disks without pairs, for no disks, and not kept by a build without them.
TEST(Incidence, PadsDisksWithoutPairsAndForgetsThePaddingWhenRebuiltWithout) {
    const auto none = [](std::size_t) { return std::uint32_t{0}; };
    Incidence inc;
    inc.build(5, 0, none, none, nullptr, true);
    ASSERT_TRUE(inc.padded());
    const double zero = 0.0;
    for (std::size_t i = 0; i < 5; ++i) {
        double fx = 0.0, fz = 0.0;
        std::size_t seen = 0;
        inc.add_forces_padded(i, &zero, &zero, fx, fz, [&](std::uint32_t k, std::uint32_t s) {
            EXPECT_EQ(k, 0U); // the zero slot, one past no pairs
            EXPECT_EQ(s, 0U);
            ++seen;
        });
        EXPECT_EQ(seen, Incidence::padded_width);
        EXPECT_EQ(std::bit_cast<std::uint64_t>(fx), 0U); // +0.0
        EXPECT_EQ(std::bit_cast<std::uint64_t>(fz), 0U);
    }
    inc.build(0, 0, none, none, nullptr, true);
    EXPECT_TRUE(inc.padded());
    inc.build(5, 0, none, none);
    EXPECT_FALSE(inc.padded());
}

// The first pair of each disk or after, where the first disks leave gaps, and for no pairs.
TEST(Incidence, FindsTheFirstPairOfEachDisk) {
    const std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs = {{5, 6}, {5, 7}, {8, 9}};
    Incidence inc;
    inc.build(
        10, pairs.size(), [&](std::size_t k) { return pairs[k].first; },
        [&](std::size_t k) { return pairs[k].second; });
    const std::vector<std::size_t> first = {0, 0, 0, 0, 0, 0, 2, 2, 2, 3, 3};
    for (std::size_t i = 0; i <= 10; ++i)
        EXPECT_EQ(inc.first_pair_of(i), first[i]) << i;
    Incidence none;
    none.build(
        10, 0, [&](std::size_t) { return 0U; }, [&](std::size_t) { return 1U; });
    for (std::size_t i = 0; i <= 10; ++i)
        EXPECT_EQ(none.first_pair_of(i), 0U) << i;
}

// The table is for lists sorted by first disk with first < second (the neighbour list, the
// bonds): anything else is refused, on one thread and on several.
TEST(Incidence, RefusesPairsOutOfOrderOrWithTheSecondDiskFirst) {
    const std::size_t n = 9000;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> sorted;
    for (std::uint32_t i = 0; i + 3 < n; ++i)
        sorted.emplace_back(i, i + 3);
    for (const std::size_t count : {std::size_t{100}, sorted.size()}) { // one thread, threaded
        for (int fault = 0; fault < 4; ++fault) {
            auto pairs = sorted;
            pairs.resize(count);
            const std::size_t at = count / 2;
            if (fault == 0)
                std::swap(pairs[at].first, pairs[at].second); // second below first
            else if (fault == 1)
                std::swap(pairs[at], pairs[at + 1]); // out of order
            else if (fault == 3)
                std::swap(pairs[at - 1], pairs[at]); // out of order across the cut at `at`
            else
                pairs[at].second = static_cast<std::uint32_t>(n); // no such disk
            // On one thread, two, and three given ranges (the last one holds the fault).
            const std::vector<std::size_t> cuts = {0, at / 2, at, count};
            for (int threads : {1, 2, 3}) {
                set_thread_count(std::min(threads, 2));
                Incidence inc;
                inc.build(
                    5, 0, [](std::size_t) { return 0U; }, [](std::size_t) { return 0U; }, nullptr,
                    true); // padded lists before the refused build
                EXPECT_THROW(inc.build(
                                 n, pairs.size(), [&](std::size_t k) { return pairs[k].first; },
                                 [&](std::size_t k) { return pairs[k].second; },
                                 threads == 3 ? &cuts : nullptr, true),
                             std::logic_error)
                    << count << " pairs, fault " << fault << ", " << threads << " threads";
                EXPECT_FALSE(inc.built_for(n)); // nothing half-built is taken for a table
                EXPECT_FALSE(inc.padded());
            }
        }
    }
    set_thread_count(0);
}

} // namespace
} // namespace mdem
