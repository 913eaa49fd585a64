#include "core/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace mdem {

bool NeighbourList::update(const ParticleStore &p) {
    if (x_ref_.size() != p.size()) {
        rebuild(p);
        return true;
    }
    const double limit2 = 0.25 * skin_ * skin_;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double dx = p.x[i] - x_ref_[i];
        const double dz = p.z[i] - z_ref_[i];
        if (dx * dx + dz * dz > limit2) {
            rebuild(p);
            return true;
        }
    }
    return false;
}

void NeighbourList::rebuild(const ParticleStore &p) {
    ++rebuilds_;
    const std::size_t n = p.size();
    x_ref_ = p.x;
    z_ref_ = p.z;
    std::swap(pairs_, scratch_);
    pairs_.clear();
    if (n == 0) {
        scratch_.clear();
        return;
    }
    double xmin = 1e300, xmax = -1e300, zmin = 1e300, zmax = -1e300, rmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!p.active[i])
            continue;
        xmin = std::min(xmin, p.x[i]);
        xmax = std::max(xmax, p.x[i]);
        zmin = std::min(zmin, p.z[i]);
        zmax = std::max(zmax, p.z[i]);
        rmax = std::max(rmax, p.r[i]);
    }
    if (rmax == 0.0) {
        scratch_.clear();
        return;
    }
    double h = 2.0 * rmax + skin_;
    // Keep the grid no larger than a few cells per disk, whatever the spread of the disks.
    const double max_cells = 4.0 * static_cast<double>(n) + 16.0;
    while (((xmax - xmin) / h + 1.0) * ((zmax - zmin) / h + 1.0) > max_cells)
        h *= 1.5;
    const auto nx = static_cast<std::size_t>((xmax - xmin) / h) + 1;
    const auto nz = static_cast<std::size_t>((zmax - zmin) / h) + 1;
    auto cell_of = [&](std::size_t i) {
        const auto cx = static_cast<std::size_t>((p.x[i] - xmin) / h);
        const auto cz = static_cast<std::size_t>((p.z[i] - zmin) / h);
        return std::min(cz, nz - 1) * nx + std::min(cx, nx - 1);
    };
    cell_start_.assign(nx * nz + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
        if (p.active[i])
            ++cell_start_[cell_of(i) + 1];
    for (std::size_t c = 0; c < nx * nz; ++c)
        cell_start_[c + 1] += cell_start_[c];
    cell_items_.assign(cell_start_[nx * nz], 0);
    {
        std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
        for (std::size_t i = 0; i < n; ++i)
            if (p.active[i])
                cell_items_[fill[cell_of(i)]++] = static_cast<std::uint32_t>(i);
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (!p.active[i])
            continue;
        const std::size_t c = cell_of(i);
        const std::size_t cx = c % nx, cz = c / nx;
        for (std::size_t bz = (cz > 0 ? cz - 1 : 0); bz <= std::min(cz + 1, nz - 1); ++bz) {
            for (std::size_t bx = (cx > 0 ? cx - 1 : 0); bx <= std::min(cx + 1, nx - 1); ++bx) {
                const std::size_t b = bz * nx + bx;
                for (std::uint32_t k = cell_start_[b]; k < cell_start_[b + 1]; ++k) {
                    const std::uint32_t j = cell_items_[k];
                    if (j <= i)
                        continue;
                    if (p.fixed[i] && p.fixed[j])
                        continue;
                    const double dx = p.x[j] - p.x[i];
                    const double dz = p.z[j] - p.z[i];
                    const double reach = p.r[i] + p.r[j] + skin_;
                    if (dx * dx + dz * dz < reach * reach)
                        pairs_.push_back({static_cast<std::uint32_t>(i), j, 0.0});
                }
            }
        }
    }
    std::sort(pairs_.begin(), pairs_.end(), [](const PairContact &a, const PairContact &b) {
        return a.i != b.i ? a.i < b.i : a.j < b.j;
    });
    // Carry the contact history over: both lists are sorted by (i, j).
    std::size_t k = 0;
    for (auto &pc : pairs_) {
        while (k < scratch_.size() &&
               (scratch_[k].i < pc.i || (scratch_[k].i == pc.i && scratch_[k].j < pc.j)))
            ++k;
        if (k < scratch_.size() && scratch_[k].i == pc.i && scratch_[k].j == pc.j)
            pc.s = scratch_[k].s;
    }
    scratch_.clear();
}

} // namespace mdem
