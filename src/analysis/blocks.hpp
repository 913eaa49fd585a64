// Blocks: the connected pieces of the intact bond network, the soil that moves as one.
// Found with a union-find over the bonds; a pure function of the disks and bonds, no I/O.
#pragma once

#include "core/bond_network.hpp"
#include "core/particle_store.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mdem {

struct BlockStats {
    // Per disk (storage index): its block's rank by size, 0 for the largest; -1 for a disk in
    // a piece smaller than the minimum size (or fixed, or lost).
    std::vector<std::int64_t> block_of;
    std::size_t blocks = 0;        // pieces with at least min_size disks
    std::size_t largest = 0;       // disks in the largest piece
    double largest_fraction = 0.0; // largest / mobile disks
};

// Pieces are ranked by size, ties by their lowest storage index, so labels are
// deterministic.
BlockStats find_blocks(const ParticleStore &p, const std::vector<Bond> &bonds,
                       std::size_t min_size);

} // namespace mdem
