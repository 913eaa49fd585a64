#include "parallel/grid.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace mdem {

namespace {

GridShape g_requested{};

// Cuts of [lo, lo + bins * width) into `parts` with equal counts (within a bin) from a
// histogram; all at lo when there is no width.
std::vector<double> equal_cuts(std::span<const std::uint64_t> count, double lo, double width,
                               int parts) {
    const std::uint64_t total = std::accumulate(count.begin(), count.end(), std::uint64_t{0});
    std::vector<double> cuts;
    std::uint64_t running = 0;
    std::size_t b = 0;
    for (int k = 1; k < parts; ++k) {
        const std::uint64_t share =
            total * static_cast<std::uint64_t>(k) / static_cast<std::uint64_t>(parts);
        while (b < count.size() && running + count[b] <= share)
            running += count[b++];
        cuts.push_back(lo + width * static_cast<double>(b));
    }
    return cuts;
}

std::size_t bin_of(double v, double lo, double width, std::size_t bins) {
    return width > 0.0 ? std::min(bins - 1, static_cast<std::size_t>((v - lo) / width)) : 0;
}

} // namespace

void request_grid_shape(GridShape shape) {
    g_requested = shape;
}
GridShape requested_grid_shape() {
    return g_requested;
}

GridShape grid_shape(int ranks, double width, double height) {
    GridShape best{ranks, 1};
    double least = std::numeric_limits<double>::infinity();
    for (int px = ranks; px >= 1; --px) {
        if (ranks % px != 0)
            continue;
        const int pz = ranks / px;
        const double perimeter = width / px + height / pz;
        if (perimeter < least * (1.0 - 1e-12)) {
            least = perimeter;
            best = {px, pz};
        }
    }
    return best;
}

PieceGrid balanced_grid(std::span<const double> x, std::span<const double> z,
                        const std::function<bool(std::size_t)> &counted, int ranks, GridShape shape,
                        Transport *collective) {
    constexpr std::size_t x_bins = 4096, z_bins = 1024;
    double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, zlo = xlo, zhi = -xlo;
    for (std::size_t k = 0; k < x.size(); ++k)
        if (counted(k) && std::isfinite(x[k]) && std::isfinite(z[k])) {
            xlo = std::min(xlo, x[k]);
            xhi = std::max(xhi, x[k]);
            zlo = std::min(zlo, z[k]);
            zhi = std::max(zhi, z[k]);
        }
    if (collective) {
        xlo = collective->min(xlo);
        zlo = collective->min(zlo);
        xhi = collective->max(xhi);
        zhi = collective->max(zhi);
    }
    if (!std::isfinite(xlo)) // no disk: one place for every cut
        xlo = xhi = zlo = zhi = 0.0;
    if (shape.px <= 0 || shape.pz <= 0)
        shape = grid_shape(ranks, xhi - xlo, zhi - zlo);
    if (shape.px * shape.pz != ranks)
        throw std::invalid_argument("a grid of " + std::to_string(shape.px) + " x " +
                                    std::to_string(shape.pz) + " pieces for " +
                                    std::to_string(ranks) + " processes");
    PieceGrid g;
    g.px = shape.px;
    g.pz = shape.pz;
    const double xw = (xhi - xlo) / static_cast<double>(x_bins);
    const double zw = (zhi - zlo) / static_cast<double>(z_bins);
    std::vector<std::uint64_t> xc(x_bins, 0);
    for (std::size_t k = 0; k < x.size(); ++k)
        if (counted(k) && std::isfinite(x[k]) && std::isfinite(z[k]))
            ++xc[bin_of(x[k], xlo, xw, x_bins)];
    if (collective)
        collective->sum(xc);
    g.x_cuts = equal_cuts(xc, xlo, xw, g.px);
    if (g.pz == 1)
        return g;
    const auto slabs = static_cast<std::size_t>(g.px);
    std::vector<std::uint64_t> zc(slabs * z_bins, 0);
    for (std::size_t k = 0; k < x.size(); ++k)
        if (counted(k) && std::isfinite(x[k]) && std::isfinite(z[k]))
            ++zc[static_cast<std::size_t>(g.slab_of(x[k])) * z_bins +
                 bin_of(z[k], zlo, zw, z_bins)];
    if (collective)
        collective->sum(zc);
    g.z_cuts.resize(slabs);
    for (std::size_t s = 0; s < slabs; ++s)
        g.z_cuts[s] = equal_cuts(std::span(zc).subspan(s * z_bins, z_bins), zlo, zw, g.pz);
    return g;
}

} // namespace mdem
