// PieceGrid is how a domain is cut among ranks: px slabs along x, each cut into pz layers
// along z (px * pz pieces; a slope, wide, is cut into slabs alone, pz = 1), the cuts placed so
// that each piece holds the same number of disks. Rank r holds the piece of slab r / pz, layer
// r % pz; slabs and layers are half-open, [cut, next cut).
#pragma once

#include "parallel/transport.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace mdem {

struct GridShape {
    int px = 0, pz = 0; // 0: chosen from the domain's shape
};

// The shape of the grid a run on mpirun asks for (`mdem run --processors PX,PZ`), or {0, 0}.
void request_grid_shape(GridShape shape);
GridShape requested_grid_shape();

// The shape for `ranks` pieces of a domain `width` x `height`: that of the least perimeter
// of a piece, width / px + height / pz (the ghosts a piece holds lie along it), the most
// slabs on a tie.
GridShape grid_shape(int ranks, double width, double height);

struct PieceGrid {
    int px = 1, pz = 1;
    std::vector<double> x_cuts;              // px - 1, ascending
    std::vector<std::vector<double>> z_cuts; // per slab, pz - 1, ascending

    int slab_of(double x) const {
        return static_cast<int>(std::upper_bound(x_cuts.begin(), x_cuts.end(), x) - x_cuts.begin());
    }
    int layer_of(int slab, double z) const {
        if (pz == 1)
            return 0;
        const auto &c = z_cuts[static_cast<std::size_t>(slab)];
        return static_cast<int>(std::upper_bound(c.begin(), c.end(), z) - c.begin());
    }
    int owner_of(double x, double z) const {
        const int s = slab_of(x);
        return s * pz + layer_of(s, z);
    }
    // Calls f(rank) for each piece that comes within `reach` of (x, z), in increasing rank.
    template <class F> void near(double x, double z, double reach, F &&f) const {
        const int s1 = slab_of(x + reach);
        for (int s = slab_of(x - reach); s <= s1; ++s) {
            const int l1 = layer_of(s, z + reach);
            for (int l = layer_of(s, z - reach); l <= l1; ++l)
                f(s * pz + l);
        }
    }
};

// The grid for `ranks` pieces that gives each the same number of the disks k for which
// counted(k) (within a bin: 4096 bins across the domain in x, 1024 in z in each slab), from
// the disks' positions; with `collective`, the disks of every rank's (each rank's own
// counted), the same grid on every rank. `shape` {0, 0}: chosen by grid_shape.
PieceGrid balanced_grid(std::span<const double> x, std::span<const double> z,
                        const std::function<bool(std::size_t)> &counted, int ranks, GridShape shape,
                        Transport *collective);

} // namespace mdem
