// WorkSplit cuts the disks [0, n) into one contiguous range per thread for the force and
// integration pass of a step, and moves the cuts so that the threads finish together: each
// thread times its own work (scaled to its own range when it did some of another's, or
// another some of its: core/chunk_queue.hpp), and a thread that took longer for its disks
// than the others for theirs gets fewer at the next step. Cores of unequal speed (or a core shared
// with another job) then do not hold the faster ones up at every barrier, and the work of uneven
// regions (a dense deposit beside flying disks) is shared by time, not by count. Every disk's
// result is computed the same way whatever range it falls in, so the cuts move the speed only,
// never a result.
#pragma once

#include <cstddef>
#include <vector>

namespace mdem {

class WorkSplit {
public:
    // Ranges are cut at multiples of this many disks (a cache line holds 8 doubles; the
    // particle store's arrays start on a line, core/vectors.hpp), so that two ranges share no
    // line of those.
    static constexpr std::size_t grain = 8;

    // Makes the split ready for n disks and `threads` threads: equal ranges the first time,
    // or when n or the number of threads has changed; the learnt shares otherwise.
    void prepare(std::size_t n, int threads);
    int threads() const { return static_cast<int>(share_.size()); }
    // Whether the split has been prepared for n disks.
    bool covers(std::size_t n) const { return !share_.empty() && cut_.back() == n; }
    std::size_t begin(int t) const { return cut_[static_cast<std::size_t>(t)]; }
    std::size_t end(int t) const { return cut_[static_cast<std::size_t>(t) + 1]; }
    // The time (s) range t took in this step, or would have taken had its thread done it all
    // (0: not known); only the thread of range t writes it.
    void record(int t, double seconds) { busy_[static_cast<std::size_t>(t)] = seconds; }
    double recorded(int t) const { return busy_[static_cast<std::size_t>(t)]; }
    // Moves the shares a part of the way towards those that equal the recorded times, and
    // cuts the disks again. Called by one thread between steps.
    void rebalance();
    // The share of the disks thread t has (for tests and profiles).
    double share(int t) const { return share_[static_cast<std::size_t>(t)]; }

private:
    void cut();
    std::size_t n_ = 0;
    std::vector<double> share_, busy_, speed_; // speed_: scratch of rebalance()
    std::vector<std::size_t> cut_{0, 0};
};

} // namespace mdem
