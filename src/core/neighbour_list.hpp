// NeighbourList keeps every pair of disks closer than r_i + r_j + skin, found with a cell
// list and kept sorted by (i, j). Each pair carries the tangential history of its contact;
// when the list is rebuilt the history of surviving pairs is carried over by a merge of the
// two sorted lists; so is the rolling spring's torque of each pair, kept beside the pairs (in
// pair order) while keep_rolling(true). Its skin test says when it must be rebuilt: once a disk has
// moved more than half the skin since the last rebuild.
#pragma once

#include "core/incidence.hpp"
#include "core/pair_search.hpp"
#include "core/particle_store.hpp"
#include "core/work_split.hpp"

#include <cstdint>
#include <vector>

namespace mdem {

struct PairContact {
    std::uint32_t i, j; // storage indices, i < j
    double s;           // tangential spring force (N); 0 when not touching
};

class NeighbourList {
public:
    explicit NeighbourList(double skin = 0.025) : skin_(skin) {}

    // The skin test, in parts for a caller that runs it on its own threads: begin_test for
    // `ranges` ranges, then test(p, begin, end, r) for each range r of disks [begin, end)
    // (any thread, each range once; best the thread that has just moved them, whose cache
    // holds their positions), then moved() after they all have: whether a disk has moved
    // more than half the skin since the last rebuild, when the list must be rebuilt. A list
    // never built, or built for other disks, has moved.
    void begin_test(std::size_t ranges) { moved_.assign(ranges, 0); }
    void test(const ParticleStore &p, std::size_t begin, std::size_t end, std::size_t r);
    bool moved(const ParticleStore &p) const;
    // Finds the pairs anew, on the threads of `split` when given (core/pair_search.hpp).
    void rebuild(const ParticleStore &p, const WorkSplit *split = nullptr);

    // Whether each pair's rolling history is kept (rolling()), carried over by rebuilds.
    void keep_rolling(bool on) {
        keep_rolling_ = on;
        rolling_.assign(on ? pairs_.size() : 0, 0.0);
    }
    bool keeps_rolling() const { return keep_rolling_; }
    // The rolling spring's torque of each pair on its first disk (N m), in pair order; empty
    // unless keep_rolling(true).
    std::vector<double> &rolling() { return rolling_; }
    const std::vector<double> &rolling() const { return rolling_; }
    std::vector<PairContact> &pairs() { return pairs_; }
    const std::vector<PairContact> &pairs() const { return pairs_; }
    double skin() const { return skin_; }
    std::uint64_t rebuilds() const { return rebuilds_; }
    // The positions at the last rebuild, against which the skin is measured.
    const std::vector<double> &x_ref() const { return x_ref_; }
    const std::vector<double> &z_ref() const { return z_ref_; }
    // Restores a saved list exactly (checkpoints): pairs with their history and references,
    // and with keep_rolling the pairs' rolling histories (zeros when none were saved).
    void restore(std::vector<PairContact> pairs, std::vector<double> x_ref,
                 std::vector<double> z_ref, std::vector<double> rolling = {}) {
        swap_in(pairs, x_ref, z_ref, rolling);
    }
    // The same, the list taking the contents of the arguments and leaving its old ones there
    // (their memory kept for a caller that restores again and again).
    void swap_in(std::vector<PairContact> &pairs, std::vector<double> &x_ref,
                 std::vector<double> &z_ref, std::vector<double> &rolling) {
        std::swap(pairs_, pairs);
        std::swap(rolling_, rolling);
        if (!keep_rolling_)
            rolling_.clear();
        else if (rolling_.size() != pairs_.size())
            rolling_.assign(pairs_.size(), 0.0);
        std::swap(x_ref_, x_ref);
        std::swap(z_ref_, z_ref);
        build_incidence();
    }
    // The first pair whose first disk is i or after (the list is sorted by (i, j)).
    std::size_t first_pair_of(std::size_t i) const;
    // The pairs of each disk, rebuilt with the list; with its padded lists
    // (Incidence::add_forces_padded) while `set_padded(true)`, the default.
    const Incidence &incidence() const { return incidence_; }
    void set_padded(bool padded) { padded_ = padded; }

private:
    double skin_;
    std::vector<PairContact> pairs_, scratch_;
    bool keep_rolling_ = false;
    std::vector<double> rolling_, rolling_scratch_;
    std::vector<std::size_t> part_start_; // where each part of the search begins in pairs_
    std::vector<std::uint8_t> moved_;     // per range of the skin test: a disk moved too far
    PairSearch search_;
    std::vector<double> x_ref_, z_ref_;
    Incidence incidence_;
    std::uint64_t rebuilds_ = 0;

    // On the threads of the search's parts when `by_parts` (their pairs are in their caches).
    void build_incidence(bool by_parts = false) {
        incidence_.build(
            x_ref_.size(), pairs_.size(), [&](std::size_t k) { return pairs_[k].i; },
            [&](std::size_t k) { return pairs_[k].j; }, by_parts ? &part_start_ : nullptr, padded_);
    }
    bool padded_ = true;
};

} // namespace mdem
