// Incidence lists the pairs (contacts or bonds) each disk takes part in, as a compressed
// sparse row table: for disk i, entries start[i] .. start[i+1] - 1, each 2 k + s for pair k
// with s = 0 when i is the pair's first disk, 1 when its second, in increasing k. Summing a
// disk's pair forces in this order gives the same sum whatever the number of threads, and
// the same as a serial loop over the pairs that adds to both disks.
#pragma once

#include "core/threads.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mdem {

class Incidence {
public:
    // Builds the table for n disks from `count` pairs whose disks are first(k), second(k).
    // The pairs are cut into one range per thread; each counts its pairs' entries per disk,
    // the counts give each (disk, range) its place, and each range writes its entries there
    // in increasing k. Ranges in order and k in order within each: every disk's entries come
    // out in increasing k, the same table for any number of threads.
    template <class First, class Second>
    void build(std::size_t n, std::size_t count, First first, Second second) {
        const int threads = parallel_worth(count) ? thread_count() : 1;
        if (threads == 1) {
            build_serial(n, count, first, second);
            return;
        }
        const auto nt = static_cast<std::size_t>(threads);
        counts_.resize(nt);
        start_.assign(n + 1, 0);
        entry_.resize(2 * count);
        const auto pairs_of = [&](std::size_t r) { return r * count / nt; };
        const auto disks_of = [&](std::size_t r) { return r * n / nt; };
        in_threads(threads, [&] {
            each_range(nt, [&](std::size_t r) {
                auto &c = counts_[r];
                c.assign(n, 0);
                for (std::size_t k = pairs_of(r); k < pairs_of(r + 1); ++k) {
                    ++c[first(k)];
                    ++c[second(k)];
                }
            });
#pragma omp barrier
            each_range(nt, [&](std::size_t r) {
                for (std::size_t i = disks_of(r); i < disks_of(r + 1); ++i) {
                    std::uint32_t sum = 0;
                    for (std::size_t q = 0; q < nt; ++q)
                        sum += counts_[q][i];
                    start_[i + 1] = sum;
                }
            });
#pragma omp barrier
#pragma omp single
            for (std::size_t i = 1; i <= n; ++i)
                start_[i] += start_[i - 1];
            // The place of each range's first entry of disk i, in range order.
            each_range(nt, [&](std::size_t r) {
                for (std::size_t i = disks_of(r); i < disks_of(r + 1); ++i) {
                    std::uint32_t at = start_[i];
                    for (std::size_t q = 0; q < nt; ++q) {
                        const std::uint32_t c = counts_[q][i];
                        counts_[q][i] = at;
                        at += c;
                    }
                }
            });
#pragma omp barrier
            each_range(nt, [&](std::size_t r) {
                auto &c = counts_[r];
                for (std::size_t k = pairs_of(r); k < pairs_of(r + 1); ++k) {
                    entry_[c[first(k)]++] = static_cast<std::uint32_t>(2 * k);
                    entry_[c[second(k)]++] = static_cast<std::uint32_t>(2 * k + 1);
                }
            });
        });
    }
    // The same table on one thread, without the counts per range: disk i's count goes to
    // start_[i + 2]; the running sums make start_[i + 1] the start of disk i. Filling disk i
    // advances start_[i + 1] to its end, which is the start of disk i + 1 and where it
    // belongs; the last element is then left over.
    template <class First, class Second>
    void build_serial(std::size_t n, std::size_t count, First first, Second second) {
        start_.assign(n + 2, 0);
        for (std::size_t k = 0; k < count; ++k) {
            ++start_[first(k) + 2];
            ++start_[second(k) + 2];
        }
        for (std::size_t i = 1; i <= n; ++i)
            start_[i + 1] += start_[i];
        entry_.resize(2 * count);
        for (std::size_t k = 0; k < count; ++k) {
            entry_[start_[first(k) + 1]++] = static_cast<std::uint32_t>(2 * k);
            entry_[start_[second(k) + 1]++] = static_cast<std::uint32_t>(2 * k + 1);
        }
        start_.pop_back();
    }

    // Adds to fx, fz the forces of disk i's pairs, in order, from per-pair arrays of the force
    // on each pair's first disk (the second disk gets the opposite), and calls more(k, s)
    // for each pair k (s as in the entries) for whatever else the caller sums.
    template <class More>
    void add_forces(std::size_t i, const double *pair_fx, const double *pair_fz, double &fx,
                    double &fz, More &&more) const {
        for (std::uint32_t e = start_[i]; e < start_[i + 1]; ++e) {
            const std::uint32_t k = entry_[e] >> 1, s = entry_[e] & 1U;
            const double sign = s ? -1.0 : 1.0;
            fx += sign * pair_fx[k];
            fz += sign * pair_fz[k];
            more(k, s);
        }
    }
    bool built_for(std::size_t n) const {
        return start_.size() == n + 1;
    }

private:
    std::vector<std::uint32_t> start_, entry_;
    std::vector<std::vector<std::uint32_t>> counts_; // per range of pairs, scratch of build
};

} // namespace mdem
