// The cell-list pair search against the definition, checked pair by pair: every pair of
// active disks, not both fixed, with |x_j - x_i| <= factor (r_i + r_j) + pad, sorted by
// (i, j), i < j; the same list on any number of threads; the neighbour list's merge, which
// carries each surviving pair's tangential history across a rebuild; and its skin rule in a
// world's steps (a disk's own motion, a restored state, disks moved by hand, the base).
#include "core/neighbour_list.hpp"
#include "core/pair_search.hpp"
#include "core/threads.hpp"
#include "core/world.hpp"
#include "io/checkpoint.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace mdem {
namespace {

using PairList = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

PairList brute_force(const ParticleStore &p, double factor, double pad) {
    PairList out;
    for (std::size_t i = 0; i < p.size(); ++i) {
        for (std::size_t j = i + 1; j < p.size(); ++j) {
            if (!p.active[i] || !p.active[j] || (p.fixed[i] && p.fixed[j]))
                continue;
            const double dx = p.x[j] - p.x[i], dz = p.z[j] - p.z[i];
            const double reach = factor * (p.r[i] + p.r[j]) + pad;
            if (dx * dx + dz * dz <= reach * reach)
                out.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
        }
    }
    return out;
}

PairList searched(const ParticleStore &p, double factor, double pad,
                  const WorkSplit *split = nullptr) {
    PairSearch search;
    search.find(p, factor, pad, split);
    PairList out;
    for (const auto &part : search.parts())
        for (const IndexPair &f : part)
            out.emplace_back(f.i, f.j);
    EXPECT_EQ(out.size(), search.count());
    return out;
}

// Disks of Table 1's radii scattered over a strip, a dense clump among them (many disks
// within a few radii, so that a cell holds far more than a packing allows), a row of fixed
// grains and a few disks taken out of the simulation. Enough of them (6000) for the search
// to run threaded.
ParticleStore scene(unsigned seed) {
    ParticleStore p;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> radius(0.05, 0.15), x(0.0, 60.0), z(0.0, 6.0);
    std::uniform_real_distribution<double> near(-0.2, 0.2);
    for (int k = 0; k < 5600; ++k)
        p.add(x(rng), z(rng), radius(rng), 2000.0);
    for (int k = 0; k < 300; ++k)
        p.add(30.0 + near(rng), 3.0 + near(rng), radius(rng), 2000.0);
    for (int k = 0; k < 100; ++k) {
        const std::size_t i = p.add(0.2 * k, -0.1, 0.1, 2000.0);
        p.fix(i);
    }
    for (std::size_t i = 0; i < p.size(); i += 97)
        p.active[i] = 0;
    return p;
}

TEST(PairSearch, FindsExactlyThePairsOfTheDefinitionInOrder) {
    const ParticleStore p = scene(7);
    for (const auto &[factor, pad] : {std::pair{1.0, 0.025}, std::pair{1.2, 0.0}}) {
        const PairList expect = brute_force(p, factor, pad);
        ASSERT_GT(expect.size(), 10000U); // the scene has pairs of every kind
        EXPECT_EQ(searched(p, factor, pad), expect) << "factor " << factor << ", pad " << pad;
    }
}

TEST(PairSearch, GivesTheSameListOnAnyNumberOfThreads) {
    const ParticleStore p = scene(11);
    set_thread_count(1);
    const PairList one = searched(p, 1.0, 0.025);
    set_thread_count(2);
    const PairList two = searched(p, 1.0, 0.025);
    set_thread_count(3);
    const PairList three = searched(p, 1.0, 0.025);
    set_thread_count(0);
    EXPECT_EQ(one, two);
    EXPECT_EQ(one, three);
}

TEST(PairSearch, GivesTheSameListOverAnySplitOfTheDisks) {
    // The ranges of a step's split, uneven and moved by measured times, as World passes them.
    const ParticleStore p = scene(11);
    const PairList equal = searched(p, 1.0, 0.025);
    for (const int threads : {1, 2, 3, 5}) {
        WorkSplit split;
        split.prepare(p.size(), threads);
        for (int t = 0; t < threads; ++t)
            split.record(t, 1.0 + 3.0 * t); // later ranges slower: the first gets more disks
        for (int k = 0; k < 20; ++k)
            split.rebalance();
        if (threads > 1) {
            ASSERT_GT(split.end(0), p.size() / static_cast<std::size_t>(threads) + 100);
        }
        set_thread_count(threads);
        EXPECT_EQ(searched(p, 1.0, 0.025, &split), equal) << threads << " ranges";
        set_thread_count(0);
    }
}

TEST(PairSearch, DisksAllInOnePlaceAllPair) {
    ParticleStore p;
    for (int k = 0; k < 40; ++k)
        p.add(1.0 + 1e-6 * k, 2.0, 0.1, 2000.0);
    EXPECT_EQ(searched(p, 1.0, 0.0).size(), 40U * 39U / 2U);
}

TEST(NeighbourList, CarriesTheHistoryOfSurvivingPairsAcrossARebuild) {
    ParticleStore p = scene(3);
    NeighbourList list(0.025);
    list.rebuild(p);
    // Each pair's history is a value that names it, so that a mix-up shows.
    for (auto &pc : list.pairs())
        pc.s = static_cast<double>(pc.i) * 1e5 + static_cast<double>(pc.j);
    // Move a few disks far enough to change their pairs, then rebuild.
    for (std::size_t i = 0; i < p.size(); i += 13)
        p.x[i] += 0.05;
    list.rebuild(p);
    const PairList now = brute_force(p, 1.0, 0.025);
    ASSERT_EQ(list.pairs().size(), now.size());
    std::set<std::pair<std::uint32_t, std::uint32_t>> before;
    {
        const ParticleStore start = scene(3);
        for (const auto &pair : brute_force(start, 1.0, 0.025))
            before.insert(pair);
    }
    std::size_t kept = 0, fresh = 0;
    for (std::size_t k = 0; k < now.size(); ++k) {
        const PairContact &pc = list.pairs()[k];
        ASSERT_EQ(pc.i, now[k].first);
        ASSERT_EQ(pc.j, now[k].second);
        const bool was = before.count({pc.i, pc.j}) > 0;
        if (was) {
            EXPECT_EQ(pc.s, static_cast<double>(pc.i) * 1e5 + static_cast<double>(pc.j));
            ++kept;
        } else {
            EXPECT_EQ(pc.s, 0.0);
            ++fresh;
        }
    }
    EXPECT_GT(kept, 1000U);
    EXPECT_GT(fresh, 10U);
}

// The skin rule in a world's step: the list is rebuilt at the first step that begins with a
// disk more than half the skin (0.0125 m) from where it was at the last rebuild. One disk
// moves at 0.8 m/s, dt = 1e-4 s: 8e-5 m a step, 0.01248 m after 156 steps, 0.01256 after 157;
// so each rebuild comes 157 steps after the last. The moving disk is alone, or stored
// before or after 4999 at rest (apart, in open space): in the first thread's disks or in
// the last one's.
WorldDef open_space() {
    WorldDef d;
    d.dt = 1e-4;
    d.gx = d.gz = 0.0;
    d.skin = 0.025;
    d.box.left = d.box.right = d.box.bottom = false;
    return d;
}

// The world of the skin rule: a disk at 0.8 m/s, stored before or after `resting` disks at
// rest (resting < 0: before), or alone.
World skin_world(int resting) {
    World w(open_space());
    const auto add_resting = [&] {
        for (int k = 0; k < std::abs(resting); ++k)
            w.particles.add(0.5 * (k % 100), 5.0 + 0.5 * (k / 100), 0.1, 2000.0);
    };
    if (resting < 0)
        w.particles.add(-5.0, 0.0, 0.1, 2000.0, 0.8, 0.0);
    add_resting();
    if (resting >= 0)
        w.particles.add(-5.0, 0.0, 0.1, 2000.0, 0.8, 0.0);
    return w;
}

// The steps, counted as w.steps() after them, among the next `steps` at which w rebuilds.
std::vector<int> rebuild_steps(World &w, int steps) {
    std::vector<int> at;
    for (int k = 0; k < steps; ++k) {
        const auto before = w.neighbours().rebuilds();
        w.step();
        if (w.neighbours().rebuilds() != before)
            at.push_back(static_cast<int>(w.steps()));
    }
    return at;
}

TEST(NeighbourList, AWorldRebuildsOnceADiskHasMovedHalfTheSkinWhateverTheThreads) {
    for (const int resting : {0, 4999, -4999}) {
        for (const int threads : {1, 2, 3}) {
            set_thread_count(threads);
            World w = skin_world(resting);
            w.initialise();
            ASSERT_EQ(w.neighbours().rebuilds(), 1U);
            const std::vector<int> at = rebuild_steps(w, 500);
            set_thread_count(0);
            EXPECT_EQ(at, (std::vector<int>{158, 315, 472})) << resting << " " << threads;
        }
    }
}

// A state restored into a new world steps on as the saved world would have: saved after 100
// steps, the list is first rebuilt at step 158; saved after 157, its disk already past half
// the skin, at its first step, 158.
TEST(NeighbourList, ARestoredWorldRebuildsWhenTheSavedOneWould) {
    mdem::testing::TempDir dir;
    for (const int threads : {1, 2}) {
        for (const int saved : {100, 157}) {
            set_thread_count(threads);
            World a = skin_world(4999);
            a.initialise();
            ASSERT_TRUE(rebuild_steps(a, saved).empty());
            save_checkpoint(dir / "a.bin", a.state(), "", "test");
            World b = skin_world(4999);
            b.restore(load_checkpoint(dir / "a.bin", "test").world);
            const std::vector<int> at = rebuild_steps(b, 500 - saved);
            set_thread_count(0);
            EXPECT_EQ(at, (std::vector<int>{158, 315, 472})) << threads << " " << saved;
        }
    }
}

// Positions written by hand between steps are tested at the next step. A disk moved by less
// than half the skin does not make the list be rebuilt; moved 0.19 m more, into another (the
// gap was 0.2 m, far beyond the skin), it touches it in that step.
TEST(NeighbourList, DisksMovedByHandAreTestedAtTheNextStep) {
    for (const int threads : {1, 2}) {
        set_thread_count(threads);
        World w(open_space());
        for (int k = 0; k < 4999; ++k)
            w.particles.add(0.5 * (k % 100), 5.0 + 0.5 * (k / 100), 0.1, 2000.0);
        const std::size_t a = w.particles.add(-5.0, 0.0, 0.1, 2000.0);
        const std::size_t b = w.particles.add(-4.6, 0.0, 0.1, 2000.0);
        w.initialise();
        EXPECT_TRUE(rebuild_steps(w, 10).empty());
        w.particles.x[a] += 0.012; // less than half the skin
        EXPECT_TRUE(rebuild_steps(w, 1).empty());
        w.particles.x[a] += 0.19; // 0.198 m from b's centre: an overlap of 2 mm
        EXPECT_EQ(rebuild_steps(w, 1), std::vector<int>{12});
        EXPECT_EQ(w.contact_count(), 1U);
        EXPECT_LT(w.particles.vx[a], 0.0); // pushed apart
        EXPECT_GT(w.particles.vx[b], 0.0);
        set_thread_count(0);
    }
}

// The schedule's moves of the base are tested: a driven disk carried by the shaking base
// (no other disk moves) makes the list be rebuilt at each step at which it begins more than
// half the skin from its place at the last rebuild.
TEST(NeighbourList, TheBaseMovedByTheScheduleIsTested) {
    WorldDef d = open_space();
    d.shaking.amplitude = 40.0;
    d.shaking.frequency = 4.0;
    d.shaking.start = 0.0;
    d.shaking.duration = 0.5;
    d.shaking.ramp_cycles = 0.5;
    d.shaking_input = ShakingInput::base_layer;
    for (const int threads : {1, 2}) {
        set_thread_count(threads);
        World w(d);
        for (int k = 0; k < 4999; ++k)
            w.particles.add(0.5 * (k % 100), 5.0 + 0.5 * (k / 100), 0.1, 2000.0);
        const std::size_t a = w.particles.add(-5.0, 0.0, 0.1, 2000.0);
        w.particles.drive(a);
        w.initialise();
        // The rule, from the base's displacement: step k begins at t = (k - 1) dt with the
        // disk at -5 + u(t).
        std::vector<int> expected;
        double ref = -5.0;
        for (int k = 1; k <= 5000; ++k) {
            const double x = -5.0 + d.shaking.displacement(static_cast<double>(k - 1) * d.dt);
            if ((x - ref) * (x - ref) > 0.25 * d.skin * d.skin) {
                expected.push_back(k);
                ref = x;
            }
        }
        ASSERT_GT(expected.size(), 20U);
        EXPECT_EQ(rebuild_steps(w, 5000), expected) << threads;
        set_thread_count(0);
    }
}

} // namespace
} // namespace mdem
