#include "core/neighbour_list.hpp"

#include "core/threads.hpp"

#include <cstddef>

namespace mdem {

bool NeighbourList::update(const ParticleStore &p) {
    if (x_ref_.size() != p.size()) {
        rebuild(p);
        return true;
    }
    const double limit2 = 0.25 * skin_ * skin_;
    const auto n = static_cast<std::ptrdiff_t>(p.size());
    int moved = 0;
#pragma omp parallel for schedule(static) reduction(| : moved) if (parallel_worth(n))
    for (std::ptrdiff_t i = 0; i < n; ++i) {
        const double dx = p.x[static_cast<std::size_t>(i)] - x_ref_[static_cast<std::size_t>(i)];
        const double dz = p.z[static_cast<std::size_t>(i)] - z_ref_[static_cast<std::size_t>(i)];
        moved |= (dx * dx + dz * dz > limit2) ? 1 : 0;
    }
    if (moved)
        rebuild(p);
    return moved != 0;
}

void NeighbourList::rebuild(const ParticleStore &p) {
    ++rebuilds_;
    x_ref_ = p.x;
    z_ref_ = p.z;
    search_.find(p, 1.0, skin_);
    std::swap(pairs_, scratch_);
    pairs_.resize(search_.count());
    // Carry the contact history over: both lists are sorted by (i, j).
    std::size_t k = 0, m = 0;
    for (const auto &part : search_.parts()) {
        for (const IndexPair f : part) {
            PairContact &pc = pairs_[m++];
            pc = {f.i, f.j, 0.0};
            while (k < scratch_.size() &&
                   (scratch_[k].i < f.i || (scratch_[k].i == f.i && scratch_[k].j < f.j)))
                ++k;
            if (k < scratch_.size() && scratch_[k].i == f.i && scratch_[k].j == f.j)
                pc.s = scratch_[k].s;
        }
    }
    build_incidence();
}

} // namespace mdem
