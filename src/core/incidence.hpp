// Incidence lists the pairs (contacts or bonds) each disk takes part in, as a compressed
// sparse row table: for disk i, entries start[i] .. start[i+1] - 1, each 2 k + s for pair k
// with s = 0 when i is the pair's first disk, 1 when its second, in increasing k. Summing a
// disk's pair forces in this order gives the same sum whatever the number of threads, and
// the same as a serial loop over the pairs that adds to both disks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mdem {

class Incidence {
public:
    // Builds the table for n disks from `count` pairs whose disks are first(k), second(k).
    template <class First, class Second>
    void build(std::size_t n, std::size_t count, First first, Second second) {
        // Disk i's count goes to start_[i + 2]; the running sums make start_[i + 1] the start
        // of disk i. Filling disk i advances start_[i + 1] to its end, which is the start of
        // disk i + 1 and where it belongs; the last element is then left over.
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
    bool built_for(std::size_t n) const { return start_.size() == n + 1; }

private:
    std::vector<std::uint32_t> start_, entry_;
};

} // namespace mdem
