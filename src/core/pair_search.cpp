#include "core/pair_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "core/threads.hpp"

namespace mdem {

std::size_t PairSearch::count() const {
    std::size_t n = 0;
    for (const auto &part : local_)
        n += part.size();
    return n;
}

void PairSearch::find(const ParticleStore &p, double factor, double pad, const WorkSplit *split) {
    for (auto &part : local_)
        part.clear(); // keeping their memory for the next search
    const std::size_t n = p.size();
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
    if (rmax == 0.0)
        return;
    double h = 2.0 * rmax * factor + pad;
    // Keep the grid no larger than a few cells per disk, whatever the spread of the disks.
    const double max_cells = 4.0 * static_cast<double>(n) + 16.0;
    while (((xmax - xmin) / h + 1.0) * ((zmax - zmin) / h + 1.0) > max_cells)
        h *= 1.5;
    const auto nx = static_cast<std::size_t>((xmax - xmin) / h) + 1;
    const auto nz = static_cast<std::size_t>((zmax - zmin) / h) + 1;
    const std::size_t cells = nx * nz;
    cell_of_.assign(n, 0);
    cell_start_.assign(cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        if (!p.active[i])
            continue;
        const auto cx = std::min(static_cast<std::size_t>((p.x[i] - xmin) / h), nx - 1);
        const auto cz = std::min(static_cast<std::size_t>((p.z[i] - zmin) / h), nz - 1);
        cell_of_[i] = static_cast<std::uint32_t>(cz * nx + cx);
        ++cell_start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c)
        cell_start_[c + 1] += cell_start_[c];
    cell_items_.assign(cell_start_[cells], 0);
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
        if (p.active[i])
            cell_items_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    // Each thread takes a contiguous range of disks and lists their pairs (i, j > i) sorted
    // by j; the ranges are read in order, so the list is the same for any thread count.
    // The cells of one row of the 3 x 3 block around a disk are consecutive, so their disks
    // are one run of cell_items_: three runs to scan. Every candidate goes through the same
    // arithmetic and is kept by moving the end of the list (whether a candidate is kept is
    // a coin toss for a branch predictor).
    const auto find_for = [&](std::size_t i, std::vector<IndexPair> &into,
                              std::vector<IndexPair> &candidates) {
        const std::size_t cx = cell_of_[i] % nx, cz = cell_of_[i] / nx;
        const std::size_t x_lo = cx > 0 ? cx - 1 : 0, x_hi = std::min(cx + 1, nx - 1);
        const std::size_t z_lo = cz > 0 ? cz - 1 : 0, z_hi = std::min(cz + 1, nz - 1);
        std::size_t most = 0;
        for (std::size_t bz = z_lo; bz <= z_hi; ++bz)
            most += cell_start_[bz * nx + x_hi + 1] - cell_start_[bz * nx + x_lo];
        if (candidates.size() < most)
            candidates.resize(most);
        IndexPair *out = candidates.data();
        std::size_t kept = 0;
        const auto ii = static_cast<std::uint32_t>(i);
        const double xi = p.x[i], zi = p.z[i], ri = p.r[i];
        const bool fixed_i = p.fixed[i] != 0;
        for (std::size_t bz = z_lo; bz <= z_hi; ++bz) {
            const std::uint32_t end = cell_start_[bz * nx + x_hi + 1];
            for (std::uint32_t k = cell_start_[bz * nx + x_lo]; k < end; ++k) {
                const std::uint32_t j = cell_items_[k];
                const double dx = p.x[j] - xi;
                const double dz = p.z[j] - zi;
                const double reach = factor * (ri + p.r[j]) + pad;
                const bool keep = (j > ii) & !(fixed_i & (p.fixed[j] != 0)) &
                                  (dx * dx + dz * dz <= reach * reach);
                out[kept] = {ii, j};
                kept += keep ? 1 : 0;
            }
        }
        // Sorted by j: a handful of pairs, an insertion sort.
        for (std::size_t a = 1; a < kept; ++a) {
            const IndexPair v = out[a];
            std::size_t b = a;
            for (; b > 0 && out[b - 1].j > v.j; --b)
                out[b] = out[b - 1];
            out[b] = v;
        }
        into.insert(into.end(), out, out + kept);
    };
    // The ranges: the caller's split when it has one for these disks, else equal ranges.
    const bool by_split = split != nullptr && split->covers(n);
    const int threads = by_split ? split->threads() : parallel_worth(n) ? thread_count() : 1;
    const auto nr = static_cast<std::size_t>(threads);
    const auto first = [&](std::size_t r) {
        return r == nr ? n : by_split ? split->begin(static_cast<int>(r)) : r * n / nr;
    };
    local_.resize(static_cast<std::size_t>(threads));
    candidates_.resize(static_cast<std::size_t>(threads));
    // Range r of the disks into part r. The thread works on vectors of its own (moved out and
    // back): the vectors' ends, moved for every disk, would otherwise sit side by side in
    // local_ and share a cache line between the threads, and two small scratch blocks could
    // share one too (a line goes from core to core at every write: the search ran no faster
    // on two threads than on one).
    in_threads(threads, [&] {
        each_range(nr, [&](std::size_t r) {
            const std::size_t begin = first(r), end = first(r + 1);
            std::vector<IndexPair> mine = std::move(local_[r]);
            std::vector<IndexPair> candidates = std::move(candidates_[r]);
            mine.clear();
            if (candidates.size() < scratch_size)
                candidates.resize(scratch_size);
            for (std::size_t i = begin; i < end; ++i)
                if (p.active[i])
                    find_for(i, mine, candidates);
            local_[r] = std::move(mine);
            candidates_[r] = std::move(candidates);
        });
    });
}

} // namespace mdem
