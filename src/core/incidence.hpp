// Incidence lists the pairs (contacts or bonds) each disk takes part in, for lists sorted by
// first disk with first < second, as the neighbour list and the bonds are. Disk i is the
// second disk of pairs that all come before its own (their first disks are lower): those
// are listed per disk (a compressed sparse row table of pair indices, increasing); the pairs
// it is first of are one run of the list, first_start_[i] .. first_start_[i + 1] - 1. So
// its pairs are visited in increasing pair index, as a serial loop over the pairs that adds
// to both disks would take them: the same sums whatever the number of threads.
#pragma once

#include "core/threads.hpp"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace mdem {

class Incidence {
public:
    // Builds the table for n disks from `count` pairs whose disks are first(k) < second(k),
    // sorted by first(k). The runs of first disks are found by ranges of the pairs. The
    // second disks: the pairs are cut into one range per thread; each counts its pairs per
    // second disk, the counts give each (disk, range) its place, and each range writes its
    // pairs there in increasing k. Ranges in order and k in order within each: every disk's
    // list comes out in increasing k, the same table for any number of threads.
    template <class First, class Second>
    void build(std::size_t n, std::size_t count, First first, Second second) {
        const int threads = parallel_worth(count) ? thread_count() : 1;
        const auto nt = static_cast<std::size_t>(threads);
        first_start_.resize(n + 1);
        second_start_.assign(n + 1, 0);
        second_.resize(count);
        const auto pairs_of = [&](std::size_t r) { return r * count / nt; };
        const auto disks_of = [&](std::size_t r) { return r * n / nt; };
        if (threads == 1) {
            if (!fill_first_starts(n, count, 0, count, first, second))
                fail();
            for (std::size_t k = 0; k < count; ++k)
                ++second_start_[second(k) + 1];
            for (std::size_t i = 1; i <= n; ++i)
                second_start_[i] += second_start_[i - 1];
            fill_.assign(second_start_.begin(), second_start_.end() - 1);
            for (std::size_t k = 0; k < count; ++k)
                second_[fill_[second(k)]++] = static_cast<std::uint32_t>(k);
            return;
        }
        counts_.resize(nt);
        ok_.assign(nt, 1);
        in_threads(threads, [&] {
            each_range(nt, [&](std::size_t r) {
                ok_[r] = fill_first_starts(n, count, pairs_of(r), pairs_of(r + 1), first, second);
                if (!ok_[r])
                    return;
                auto &c = counts_[r];
                c.assign(n, 0);
                for (std::size_t k = pairs_of(r); k < pairs_of(r + 1); ++k)
                    ++c[second(k)];
            });
#pragma omp barrier
            for (const std::uint8_t ok : ok_)
                if (!ok)
                    return; // every thread, after the same barrier
            each_range(nt, [&](std::size_t r) {
                for (std::size_t i = disks_of(r); i < disks_of(r + 1); ++i) {
                    std::uint32_t sum = 0;
                    for (std::size_t q = 0; q < nt; ++q)
                        sum += counts_[q][i];
                    second_start_[i + 1] = sum;
                }
            });
#pragma omp barrier
#pragma omp single
            for (std::size_t i = 1; i <= n; ++i)
                second_start_[i] += second_start_[i - 1];
            // The place of each range's first pair of disk i, in range order.
            each_range(nt, [&](std::size_t r) {
                for (std::size_t i = disks_of(r); i < disks_of(r + 1); ++i) {
                    std::uint32_t at = second_start_[i];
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
                for (std::size_t k = pairs_of(r); k < pairs_of(r + 1); ++k)
                    second_[c[second(k)]++] = static_cast<std::uint32_t>(k);
            });
        });
        for (const std::uint8_t ok : ok_)
            if (!ok)
                fail();
    }

    // Adds to fx, fz the forces of disk i's pairs, in increasing pair index, from per-pair
    // arrays of the force on each pair's first disk (the second disk gets the opposite), and
    // calls more(k, s) for each pair k, s = 0 when i is its first disk and 1 when its second,
    // for whatever else the caller sums.
    template <class More>
    void add_forces(std::size_t i, const double *pair_fx, const double *pair_fz, double &fx,
                    double &fz, More &&more) const {
        for (std::uint32_t e = second_start_[i]; e < second_start_[i + 1]; ++e) {
            const std::uint32_t k = second_[e];
            fx -= pair_fx[k];
            fz -= pair_fz[k];
            more(k, 1U);
        }
        for (std::uint32_t k = first_start_[i]; k < first_start_[i + 1]; ++k) {
            fx += pair_fx[k];
            fz += pair_fz[k];
            more(k, 0U);
        }
    }
    // The first pair whose first disk is i or after (i <= n).
    std::size_t first_pair_of(std::size_t i) const {
        return first_start_[i];
    }
    bool built_for(std::size_t n) const {
        return second_start_.size() == n + 1;
    }

private:
    std::vector<std::uint32_t> first_start_;  // disk i is first of pairs [first_start_[i], [i + 1])
    std::vector<std::uint32_t> second_start_; // disk i is second of second_[second_start_[i] ..]
    std::vector<std::uint32_t> second_;
    std::vector<std::uint32_t> fill_;                // scratch of the serial build
    std::vector<std::vector<std::uint32_t>> counts_; // per range of pairs, scratch of build

    std::vector<std::uint8_t> ok_; // per range of pairs: its pairs were in order

    [[noreturn]] void fail() {
        second_start_.clear(); // not built
        throw std::logic_error("Incidence::build: the pairs are not (first < second < n) in "
                               "order of first disks");
    }
    // first_start_[d] for the disks d whose run begins at a pair of [a, b) (the run of the
    // first pair's disk and those of any disks without pairs before it), and for the disks
    // after the last pair's when b = count. False, with nothing written past the first bad
    // pair, when a pair of [a, b) is not first < second < n in order of first disks.
    template <class First, class Second>
    bool fill_first_starts(std::size_t n, std::size_t count, std::size_t a, std::size_t b,
                           First first, Second second) {
        for (std::size_t k = a; k < b; ++k) {
            if (!(first(k) < second(k) && second(k) < n && (k == 0 || first(k - 1) <= first(k))))
                return false;
            const std::size_t from = k == 0 ? 0 : static_cast<std::size_t>(first(k - 1)) + 1;
            for (std::size_t d = from; d <= static_cast<std::size_t>(first(k)); ++d)
                first_start_[d] = static_cast<std::uint32_t>(k);
        }
        if (b == count)
            for (std::size_t d = count == 0 ? 0 : static_cast<std::size_t>(first(count - 1)) + 1;
                 d <= n; ++d)
                first_start_[d] = static_cast<std::uint32_t>(count);
        return true;
    }
};

} // namespace mdem
