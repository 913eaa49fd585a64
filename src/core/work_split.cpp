#include "core/work_split.hpp"

#include <algorithm>

namespace mdem {

void WorkSplit::prepare(std::size_t n, int threads) {
    const auto t = static_cast<std::size_t>(std::max(threads, 1));
    if (n == n_ && share_.size() == t)
        return;
    n_ = n;
    share_.assign(t, 1.0 / static_cast<double>(t));
    busy_.assign(t, 0.0);
    cut();
}

void WorkSplit::cut() {
    const std::size_t t = share_.size();
    cut_.assign(t + 1, 0);
    double acc = 0.0;
    for (std::size_t k = 1; k < t; ++k) {
        acc += share_[k - 1];
        const auto c = static_cast<std::size_t>(acc * static_cast<double>(n_) + 0.5);
        cut_[k] = std::clamp(c / grain * grain, cut_[k - 1], n_);
    }
    cut_[t] = n_;
}

void WorkSplit::rebalance() {
    const std::size_t t = share_.size();
    if (t < 2)
        return;
    // Each thread's speed in disks per second this step; a thread with no time or no disks
    // keeps its share (nothing was learnt about it).
    speed_.resize(t);
    double total = 0.0;
    for (std::size_t k = 0; k < t; ++k) {
        const auto size = static_cast<double>(cut_[k + 1] - cut_[k]);
        if (busy_[k] <= 0.0 || size <= 0.0)
            return;
        speed_[k] = size / busy_[k];
        total += speed_[k];
    }
    // A quarter of the way each step: one step's times are noisy (an interrupt, a page
    // fault), and the work moves slowly compared with a step. The target is each thread's
    // part of the total speed, but at least an eighth of an equal share, so that a thread's
    // speed stays measurable: the threads under that floor get it, the others share the rest
    // in proportion to their speeds. Shares and target both sum to one, so the mix does too.
    const double floor = 0.125 / static_cast<double>(t);
    double floored = 0.0, free = 0.0; // the floors given, the speed parts above the floor
    for (std::size_t k = 0; k < t; ++k) {
        speed_[k] /= total;
        if (speed_[k] < floor)
            floored += floor;
        else
            free += speed_[k];
    }
    for (std::size_t k = 0; k < t; ++k) {
        const double target = speed_[k] < floor ? floor : speed_[k] * (1.0 - floored) / free;
        share_[k] += 0.25 * (target - share_[k]);
    }
    cut();
}

} // namespace mdem
