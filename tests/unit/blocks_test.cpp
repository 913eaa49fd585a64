// Blocks are the connected pieces of the intact bond network.
#include "analysis/blocks.hpp"

#include <gtest/gtest.h>

namespace mdem {
namespace {

TEST(Blocks, AreTheConnectedPiecesOfTheBondNetworkRankedBySize) {
    ParticleStore p;
    for (int k = 0; k < 10; ++k)
        p.add(0.3 * k, 0.1, 0.1, 2000.0);
    // Pieces: {0,1,2,3} {4,5,6} {7} {8,9}; bonds listed out of order on purpose.
    const std::vector<Bond> bonds = {{5, 6, 0, 0, 1}, {0, 1, 0, 0, 1}, {8, 9, 0, 0, 1},
                                     {2, 3, 0, 0, 1}, {4, 5, 0, 0, 1}, {1, 2, 0, 0, 1}};
    const BlockStats s = find_blocks(p, bonds, 2);
    EXPECT_EQ(s.blocks, 3U);
    EXPECT_EQ(s.largest, 4U);
    EXPECT_DOUBLE_EQ(s.largest_fraction, 0.4);
    const std::vector<std::int64_t> expected = {0, 0, 0, 0, 1, 1, 1, -1, 2, 2};
    EXPECT_EQ(s.block_of, expected);
    EXPECT_EQ(find_blocks(p, bonds, 4).blocks, 1U);
    EXPECT_EQ(find_blocks(p, {}, 1).blocks, 10U);
}

} // namespace
} // namespace mdem
