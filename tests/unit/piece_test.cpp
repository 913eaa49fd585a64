// The cut of a domain among ranks (parallel/grid.hpp) and a piece's deals (parallel/piece.hpp)
// without MPI: the grid's shape and its balance, the pieces within reach of a point, and a
// world stepped as one rank's piece (every rebuild a deal: the world restored from its own
// records, its pairs and bonds renumbered and merged) ending with the bits of the world
// stepped whole. The runs on several ranks are tests/mpi/mpi_test.sh's.
#include "parallel/grid.hpp"
#include "parallel/piece.hpp"
#include "run/stabilise.hpp"
#include "scenario/builder.hpp"
#include "support/state_hash.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

namespace mdem {
namespace {

// One process as its own transport: what it sends it gets.
class OneRank final : public Transport {
public:
    int rank() const override { return 0; }
    int size() const override { return 1; }
    bool any(bool here) override { return here; }
    double max(double here) override { return here; }
    double min(double here) override { return here; }
    void sum(std::span<std::uint64_t>) override {}
    std::vector<Bytes> all_to_all(std::vector<Bytes> to) override { return to; }
    void gather(const Bytes &mine, std::vector<Bytes> &all) override { all.assign(1, mine); }
    void broadcast(Bytes &) override {}
    void exchange(std::span<const Outgoing> out, std::span<const Incoming> in) override {
        EXPECT_TRUE(out.empty() && in.empty()) << "one rank has no peer";
    }
};

TEST(PieceGrid, ItsShapeHasTheLeastPerimeterAPiece) {
    const auto shape = [](int ranks, double w, double h) {
        const GridShape g = grid_shape(ranks, w, h);
        return std::pair{g.px, g.pz};
    };
    EXPECT_EQ(shape(4, 100.0, 3.0), std::pair(4, 1)); // a slope: slabs
    EXPECT_EQ(shape(4, 3.0, 100.0), std::pair(1, 4)); // a column: layers
    EXPECT_EQ(shape(4, 10.0, 10.0), std::pair(2, 2));
    EXPECT_EQ(shape(6, 30.0, 20.0), std::pair(3, 2)); // 10 + 10 against 15 + 6.7 and 5 + 20
    EXPECT_EQ(shape(7, 1.0, 1.0), std::pair(7, 1));   // a prime: slabs, the most on a tie
}

// 10000 disks spread over 100 m x 10 m: four pieces of 2 x 2 hold 2500 each, within the
// disks of a bin (a 4096th of the width, a 1024th of the height); each point's pieces within
// reach include the owner of every disk within that reach.
TEST(PieceGrid, ItsPiecesHoldEqualSharesAndItsReachCoversTheirNeighbours) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> ux(0.0, 100.0), uz(0.0, 10.0);
    std::vector<double> x(10000), z(10000);
    for (std::size_t k = 0; k < x.size(); ++k) {
        x[k] = ux(rng);
        z[k] = uz(rng);
    }
    const PieceGrid g = balanced_grid(
        x, z, [](std::size_t) { return true; }, 4, {2, 2}, nullptr);
    ASSERT_EQ(g.px, 2);
    ASSERT_EQ(g.pz, 2);
    std::vector<int> held(4, 0);
    for (std::size_t k = 0; k < x.size(); ++k)
        ++held[static_cast<std::size_t>(g.owner_of(x[k], z[k]))];
    for (const int h : held)
        EXPECT_NEAR(h, 2500, 20);
    const double reach = 0.5;
    for (std::size_t k = 0; k < x.size(); k += 37) {
        std::set<int> near;
        g.near(x[k], z[k], reach, [&](int r) { near.insert(r); });
        for (std::size_t j = 0; j < x.size(); ++j) {
            if (std::abs(x[j] - x[k]) <= reach && std::abs(z[j] - z[k]) <= reach) {
                EXPECT_TRUE(near.count(g.owner_of(x[j], z[j]))) << k << " " << j;
            }
        }
    }
    EXPECT_THROW(balanced_grid(
                     x, z, [](std::size_t) { return true; }, 4, {3, 1}, nullptr),
                 std::invalid_argument);
}

// A bonded bank shaken at its base, stepped 1500 steps whole, and again as the one piece of one
// rank: the same state, histories, bonds and crack events, through several deals.
TEST(Piece, OneRanksPieceStepsAsTheWholeWorld) {
    Scenario s;
    s.packing.method = PackingSpec::Method::hex;
    s.packing.width = 20.0;
    s.packing.height = 4.0;
    s.box.floor_length = 10.0;
    s.bonds.enabled = true;
    s.shaking.amplitude = 8.0;
    const Assembly a = make_assembly(s);
    const auto built = [&] {
        BuiltWorld b = build_world(s, a);
        drive_base_layer(s, b.world);
        return b;
    };
    BuiltWorld whole = built(), cut = built();
    std::vector<CrackEvent> whole_cracks, cut_cracks;
    constexpr int steps = 1500;
    for (int k = 0; k < steps; ++k) {
        whole.world.step();
        whole_cracks.insert(whole_cracks.end(), whole.world.step_events().begin(),
                            whole.world.step_events().end());
    }
    OneRank one;
    {
        Piece piece(cut.world, one);
        for (int k = 0; k < steps; ++k)
            piece.step();
        EXPECT_GE(piece.traffic().deals, 3U); // the list was found anew, the disks dealt
        EXPECT_EQ(piece.ghost_count(), 0U);
        piece.gather(cut.world, cut_cracks);
    }
    EXPECT_EQ(cut.world.steps(), whole.world.steps());
    EXPECT_EQ(hash_state(cut.world.particles, cut.world.bonds().bonds()),
              hash_state(whole.world.particles, whole.world.bonds().bonds()));
    const auto &pw = whole.world.neighbours().pairs(), &pc = cut.world.neighbours().pairs();
    ASSERT_EQ(pc.size(), pw.size());
    for (std::size_t k = 0; k < pw.size(); ++k) {
        EXPECT_EQ(pc[k].i, pw[k].i);
        EXPECT_EQ(pc[k].j, pw[k].j);
        EXPECT_EQ(pc[k].s, pw[k].s) << k; // the tangential history, bit for bit
    }
    EXPECT_EQ(cut.world.bonds().break_counts(), whole.world.bonds().break_counts());
    EXPECT_GT(whole_cracks.size(), 0U);
    ASSERT_EQ(cut_cracks.size(), whole_cracks.size());
    for (std::size_t k = 0; k < whole_cracks.size(); ++k) {
        EXPECT_EQ(cut_cracks[k].id_i, whole_cracks[k].id_i);
        EXPECT_EQ(cut_cracks[k].id_j, whole_cracks[k].id_j);
        EXPECT_EQ(cut_cracks[k].time, whole_cracks[k].time);
    }
}

} // namespace
} // namespace mdem
