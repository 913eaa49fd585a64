#include "core/pair_search.hpp"

#include <algorithm>
#include <chrono>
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
    // The threads: the caller's split's when it has one for these disks. Their ranges are the
    // search's own: first the caller's (a step's pair ranges: each thread finds the pairs it
    // will compute), then moved from search to search so that the threads finish together
    // (the cost of a disk's search varies along the storage order: the floor's grains, the
    // free surface).
    const bool by_split = split != nullptr && split->covers(n);
    const int threads = by_split ? split->threads() : parallel_worth(n) ? thread_count() : 1;
    const auto nr = static_cast<std::size_t>(threads);
    if (by_split && !(balance_.covers(n) && balance_.threads() == threads))
        balance_ = *split;
    balance_.prepare(n, threads);
    const auto first = [&](std::size_t r) {
        return r == nr ? n : balance_.begin(static_cast<int>(r));
    };
    local_.resize(nr);
    candidates_.resize(nr);
    bounds_.resize(nr);
    double h = 0.0, xmin = 0.0, zmin = 0.0;
    std::size_t nx = 0, nz = 0;
    constexpr auto none = ~std::uint32_t{0}; // the cell of an inactive disk
    // Each thread takes a contiguous range of disks and lists their pairs (i, j > i) sorted
    // by j; the ranges are read in order, so the list is the same for any thread count.
    // The cells of one row of the 3 x 3 block around a disk are consecutive, so their disks
    // are one run of cell_items_: three runs to scan, each from its first cell with a disk
    // after i (a cell's disks are in increasing index). Every candidate goes through the same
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
            std::size_t c = bz * nx + x_lo;
            const std::size_t c_end = bz * nx + x_hi + 1;
            // Not the leading cells whose disks all come before i (a cell's disks are in
            // increasing index, its last the highest): in row order the row below and the
            // cell to the left, four of the nine.
            while (c < c_end && (cell_start_[c + 1] == cell_start_[c] ||
                                 cell_items_[cell_start_[c + 1] - 1] <= ii))
                ++c;
            const std::uint32_t end = cell_start_[c_end];
            for (std::uint32_t k = cell_start_[c]; k < end; ++k) {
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
    // The disks are binned on the threads, each range by its own thread (whose cache holds
    // them): their bounds, then each disk's cell; only the count of the cells' disks is
    // serial, and it reads the cells alone.
    in_threads(threads, [&] {
        each_range(nr, [&](std::size_t r) {
            Bounds b;
            for (std::size_t i = first(r); i < first(r + 1); ++i) {
                if (p.active[i])
                    b.take(p.x[i], p.x[i], p.z[i], p.z[i], p.r[i]);
            }
            bounds_[r] = b;
        });
#pragma omp barrier
#pragma omp single
        {
            Bounds all;
            for (const Bounds &b : bounds_)
                all.take(b.xmin, b.xmax, b.zmin, b.zmax, b.rmax);
            if (all.rmax > 0.0) {
                h = 2.0 * all.rmax * factor + pad;
                // Keep the grid no larger than a few cells per disk, whatever their spread.
                const double max_cells = 4.0 * static_cast<double>(n) + 16.0;
                while (((all.xmax - all.xmin) / h + 1.0) * ((all.zmax - all.zmin) / h + 1.0) >
                       max_cells)
                    h *= 1.5;
                xmin = all.xmin;
                zmin = all.zmin;
                nx = static_cast<std::size_t>((all.xmax - all.xmin) / h) + 1;
                nz = static_cast<std::size_t>((all.zmax - all.zmin) / h) + 1;
                cell_of_.resize(n);
            }
        }
        if (h == 0.0)
            return; // no active disk: no pairs (every thread, after the same barrier)
        each_range(nr, [&](std::size_t r) {
            for (std::size_t i = first(r); i < first(r + 1); ++i) {
                if (!p.active[i]) {
                    cell_of_[i] = none;
                    continue;
                }
                const auto cx = std::min(static_cast<std::size_t>((p.x[i] - xmin) / h), nx - 1);
                const auto cz = std::min(static_cast<std::size_t>((p.z[i] - zmin) / h), nz - 1);
                cell_of_[i] = static_cast<std::uint32_t>(cz * nx + cx);
            }
        });
#pragma omp barrier
#pragma omp single
        {
            const std::size_t cells = nx * nz;
            cell_start_.assign(cells + 1, 0);
            for (const std::uint32_t c : cell_of_)
                if (c != none)
                    ++cell_start_[c + 1];
            for (std::size_t c = 0; c < cells; ++c)
                cell_start_[c + 1] += cell_start_[c];
            cell_items_.resize(cell_start_[cells]);
            fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
            for (std::size_t i = 0; i < n; ++i)
                if (cell_of_[i] != none)
                    cell_items_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
        }
        // Range r of the disks into part r. The thread works on vectors of its own (moved out
        // and back): the vectors' ends, moved for every disk, would otherwise sit side by side
        // in local_ and share a cache line between the threads, and two small scratch blocks
        // could share one too (a line goes from core to core at every write: the search ran
        // no faster on two threads than on one).
        each_range(nr, [&](std::size_t r) {
            const auto t0 = std::chrono::steady_clock::now();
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
            const std::chrono::duration<double> busy = std::chrono::steady_clock::now() - t0;
            balance_.record(static_cast<int>(r), busy.count());
        });
    });
    if (h > 0.0)
        balance_.rebalance();
}

} // namespace mdem
