#include "core/bond_network.hpp"

#include "core/pair_search.hpp"
#include "core/simd.hpp"

#include <algorithm>
#include <cstdint>
#include <numbers>

namespace mdem {

BondLaw BondLaw::make(double kcn, double kcs, double dcr1, double dcr2, double c_dem,
                      double friction_deg) {
    BondLaw law;
    law.kcn = kcn;
    law.kcs = kcs;
    law.dcr1 = dcr1;
    law.dcr2 = dcr2;
    law.c_dem = c_dem;
    law.tan_phi = std::tan(friction_deg * std::numbers::pi / 180.0);
    return law;
}

std::size_t BondNetwork::form(const ParticleStore &p, const BondLaw &law,
                              std::vector<BondLaw> pair_laws, std::uint32_t materials) {
    law_ = law;
    pair_laws_ = std::move(pair_laws);
    materials_ = materials;
    // A search of its own, whose memory goes when the bonds are formed (once or twice a run).
    PairSearch search;
    search.find(p, law.dcr1, 0.0);
    bonds_.clear();
    bonds_.shrink_to_fit(); // the old bonds' memory before the new
    bonds_.reserve(search.count());
    for (const auto &part : search.parts()) {
        for (const IndexPair &c : part) {
            if (p.fixed[c.i] || p.fixed[c.j])
                continue; // the floor's grains are not soil
            const double dx = p.x[c.j] - p.x[c.i];
            const double dz = p.z[c.j] - p.z[c.i];
            const double len = std::sqrt(dx * dx + dz * dz);
            if (len == 0.0)
                continue;
            bonds_.push_back({c.i, c.j, dx, dz, len});
        }
    }
    dead_.assign(bonds_.size(), 0);
    dead_count_ = 0;
    formed_ = true;
    formed_count_ = bonds_.size();
    set_theta_ref(p);
    build_incidence(p.size());
    breaks_ = {};
    return bonds_.size();
}

void BondNetwork::start_counting() {
    compact();
    formed_count_ = bonds_.size();
    breaks_ = {};
}

void BondNetwork::rereference(const ParticleStore &p) {
    for (Bond &b : bonds_) {
        b.dx = p.x[b.j] - p.x[b.i];
        b.dz = p.z[b.j] - p.z[b.i];
        b.dlen = std::sqrt(b.dx * b.dx + b.dz * b.dz);
    }
    set_theta_ref(p);
}

void BondNetwork::set_theta_ref(const ParticleStore &p) {
    if (law_.corotational)
        theta_ref_.assign(p.theta.begin(), p.theta.end());
    else
        theta_ref_.clear();
}

namespace {

// What the first pass over the bonds reads and writes. r, cos_a, sin_a and tq: the
// corotational law only.
struct BondArrays {
    const Bond *bonds;
    const double *x, *z, *r, *cos_a, *sin_a;
    double *fx, *fz, *tq;
    std::uint8_t *dead;
    // Zoned only: each disk's material and the pair laws.
    const std::uint8_t *material;
    const BondLaw *laws;
    std::uint32_t materials;
};

// dead_ of a bond that breaks at this step, until the pass has written its event.
constexpr std::uint8_t breaks_now = 2;

// Bond b at the relative vector (bx, bz) = x_j - x_i: its law (force, break check) and, for
// the corotational law, its torques ti, tj on I and J.
template <bool Corotational>
BondLaw::Result bond_at(const BondLaw &law, const Bond &b, double bx, double bz, const double *r,
                        const double *cos_a, const double *sin_a, double &ti, double &tj) {
    if constexpr (Corotational) {
        const double wi = r[b.i] / (r[b.i] + r[b.j]);
        double dsx, dsz;
        corotated_neutral(b.dx, b.dz, wi, cos_a[b.i], sin_a[b.i], cos_a[b.j], sin_a[b.j], dsx, dsz);
        const BondLaw::Result f = law.evaluate(bx, bz, dsx, dsz, b.dlen);
        // The force acts at the point dividing b in the ratio of the radii: torques
        // w_i (b x F) on I and w_j (b x F) on J, whose sum balances the couple of the two
        // forces, so the pair's angular momentum is kept.
        const double moment = bx * f.fz - bz * f.fx;
        ti = wi * moment;
        tj = (1.0 - wi) * moment;
        return f;
    } else {
        ti = tj = 0.0;
        return law.evaluate(bx, bz, b.dx, b.dz, b.dlen);
    }
}

// Bonds [begin, end): each one's force (and torques) into its own slots, zeros for a dead bond
// and for one that breaks now (breakable), which is marked breaks_now. Vectorised: with no
// branch, so that the compiler vectorises the loop, masks keeping what an acting bond's law
// gives; otherwise (scalar code, faster with branches, which are predicted) dead and breaking
// bonds skipped. The slots written are the bonds' own, which nothing the loop reads overlaps.
// Returns whether any bond breaks now.
template <bool Corotational, bool Vectorised, bool Zoned = false>
[[gnu::always_inline]] inline bool
bond_slots(const BondLaw law, const Bond *__restrict bonds, const double *__restrict x,
           const double *__restrict z, const double *__restrict r, const double *__restrict cos_a,
           const double *__restrict sin_a, double *__restrict fx, double *__restrict fz,
           double *__restrict tq, std::uint8_t *__restrict dead, std::size_t begin, std::size_t end,
           bool breakable, const std::uint8_t *__restrict material = nullptr,
           const BondLaw *__restrict laws = nullptr, std::uint32_t materials = 0) {
    const std::uint64_t can = breakable ? 1U : 0U;
    std::uint64_t any = 0;
    for (std::size_t k = begin; k < end; ++k) {
        const Bond &b = bonds[k];
        const std::uint64_t was = dead[k];
        std::uint64_t acts = ~std::uint64_t{0};
        if constexpr (!Vectorised)
            if (was != 0)
                acts = 0;
        double ti = 0.0, tj = 0.0;
        BondLaw::Result f{0.0, 0.0, 0.0, 0.0, BreakMode::none};
        const BondLaw &bond_law = [&]() -> const BondLaw & {
            if constexpr (Zoned)
                return laws[std::size_t{material[b.i]} * materials + material[b.j]];
            else
                return law;
        }();
        if (Vectorised || acts != 0)
            f = bond_at<Corotational>(bond_law, b, x[b.j] - x[b.i], z[b.j] - z[b.i], r, cos_a,
                                      sin_a, ti, tj);
        const std::uint64_t now =
            can & static_cast<std::uint64_t>(f.broken != BreakMode::none) & (was ^ 1U);
        if constexpr (Vectorised) {
            acts = mask_if((now | was) == 0); // all ones for a bond that acts
            dead[k] = static_cast<std::uint8_t>(was | (now << 1U));
        } else if (now != 0) {
            acts = 0;
            dead[k] = breaks_now;
        }
        fx[k] = masked(f.fx, acts);
        fz[k] = masked(f.fz, acts);
        if constexpr (Corotational) {
            tq[2 * k] = masked(ti, acts);
            tq[2 * k + 1] = masked(tj, acts);
        }
        any |= now;
    }
    return any != 0;
}
template <bool Corotational, bool Vectorised, bool Zoned = false>
[[gnu::always_inline]] inline bool bond_slots(const BondLaw &law, const BondArrays &a,
                                              std::size_t begin, std::size_t end, bool breakable) {
    if constexpr (Zoned)
        return bond_slots<Corotational, Vectorised, true>(
            law, a.bonds, a.x, a.z, a.r, a.cos_a, a.sin_a, a.fx, a.fz, a.tq, a.dead, begin, end,
            breakable, a.material, a.laws, a.materials);
    else
        return bond_slots<Corotational, Vectorised>(law, a.bonds, a.x, a.z, a.r, a.cos_a, a.sin_a,
                                                    a.fx, a.fz, a.tq, a.dead, begin, end,
                                                    breakable);
}

// The kernel's two versions (core/simd.hpp).
template <bool Corotational>
bool portable_slots(const BondLaw &law, const BondArrays &a, std::size_t begin, std::size_t end,
                    bool breakable) {
    return bond_slots<Corotational, false>(law, a, begin, end, breakable);
}
template <bool Corotational>
MDEM_AVX2 bool avx2_slots(const BondLaw &law, const BondArrays &a, std::size_t begin,
                          std::size_t end, bool breakable) {
    return bond_slots<Corotational, true>(law, a, begin, end, breakable);
}
// A zoned world's: scalar, the laws gathered per bond.
template <bool Corotational>
bool zoned_slots(const BondLaw &law, const BondArrays &a, std::size_t begin, std::size_t end,
                 bool breakable) {
    return bond_slots<Corotational, false, true>(law, a, begin, end, breakable);
}

} // namespace

// The first pass over bonds [begin, end): each bond's force (and, corotational, torques) into
// its own slots; then, in the rare step where some break, their events in bond order.
template <bool Corotational, bool Zoned>
void BondNetwork::bond_forces(const ParticleStore &p, std::size_t begin, std::size_t end,
                              bool breakable, double time, std::vector<IndexedEvent> &events) {
    const BondArrays a{bonds_.data(),     p.x.data(),        p.z.data(), p.r.data(), cos_a_.data(),
                       sin_a_.data(),     fx_.data(),        fz_.data(), tq_.data(), dead_.data(),
                       p.material.data(), pair_laws_.data(), materials_};
    bool any = false;
    if constexpr (Zoned)
        any = zoned_slots<Corotational>(law_, a, begin, end, breakable);
    else
        any = avx2_in_use() ? avx2_slots<Corotational>(law_, a, begin, end, breakable)
                            : portable_slots<Corotational>(law_, a, begin, end, breakable);
    if (!any)
        return;
    for (std::size_t k = begin; k < end; ++k) {
        if (dead_[k] != breaks_now)
            continue;
        dead_[k] = 1; // no force from the step it breaks on
        const Bond &b = bonds_[k];
        const double bx = p.x[b.j] - p.x[b.i], bz = p.z[b.j] - p.z[b.i];
        double ti, tj;
        const BondLaw::Result f =
            bond_at<Corotational>(law_of(p, b), b, bx, bz, a.r, a.cos_a, a.sin_a, ti, tj);
        const double blen = std::sqrt(bx * bx + bz * bz);
        events.push_back(
            {k,
             {time, p.id[b.i], p.id[b.j], 0.5 * (p.x[b.i] + p.x[b.j]), 0.5 * (p.z[b.i] + p.z[b.j]),
              bx / blen, bz / blen, blen / b.dlen - 1.0, f.broken}});
    }
}

// Two passes, as for the contacts: each bond's force and break check into its own slot;
// then each disk sums the forces of its intact bonds in bond order. The events are kept in
// bond order, so that nothing depends on the number of threads.
void BondNetwork::compute(ParticleStore &p, double time, bool breakable,
                          std::vector<CrackEvent> &events) {
    begin_step(p.size(), 1);
    angles(p, 0, p.size());
    forces(p, 0, bonds_.size(), breakable, time, 0);
    end_step(events);
    for (std::size_t i = 0; i < p.size(); ++i) {
        double fx = p.fx[i], fz = p.fz[i], tq = p.torque[i];
        add_forces(i, fx, fz, tq);
        p.fx[i] = fx;
        p.fz[i] = fz;
        p.torque[i] = tq;
    }
}

void BondNetwork::begin_step(std::size_t disks, int threads) {
    if (!incidence_valid_ || !incidence_.built_for(disks))
        build_incidence(disks);
    fx_.resize(bonds_.size());
    fz_.resize(bonds_.size());
    dead_.resize(bonds_.size(), 0);
    if (law_.corotational) {
        cos_a_.resize(disks);
        sin_a_.resize(disks);
        tq_.resize(2 * bonds_.size());
    }
    thread_events_.resize(static_cast<std::size_t>(std::max(threads, 1)));
    for (auto &e : thread_events_)
        e.clear();
}

void BondNetwork::angles(const ParticleStore &p, std::size_t begin, std::size_t end) {
    if (!law_.corotational)
        return;
    for (std::size_t i = begin; i < end; ++i) {
        const double a = p.theta[i] - theta_ref_[i];
        cos_a_[i] = std::cos(a);
        sin_a_[i] = std::sin(a);
    }
}

void BondNetwork::forces(const ParticleStore &p, std::size_t begin, std::size_t end, bool breakable,
                         double time, int thread) {
    auto &events = thread_events_[static_cast<std::size_t>(thread)];
    const bool zoned = materials_ > 1;
    if (law_.corotational)
        zoned ? bond_forces<true, true>(p, begin, end, breakable, time, events)
              : bond_forces<true, false>(p, begin, end, breakable, time, events);
    else
        zoned ? bond_forces<false, true>(p, begin, end, breakable, time, events)
              : bond_forces<false, false>(p, begin, end, breakable, time, events);
}

void BondNetwork::end_step(std::vector<CrackEvent> &events) {
    // The threads found them in the order they took their ranges' chunks: into bond order.
    joined_events_.clear();
    for (const auto &part : thread_events_)
        joined_events_.insert(joined_events_.end(), part.begin(), part.end());
    std::sort(joined_events_.begin(), joined_events_.end(),
              [](const IndexedEvent &a, const IndexedEvent &b) { return a.bond < b.bond; });
    for (const IndexedEvent &ie : joined_events_) {
        events.push_back(ie.event);
        breaks_.at(static_cast<std::size_t>(ie.event.mode) - 1) += 1; // a break is never none
        ++dead_count_;
    }
}

std::size_t BondNetwork::first_bond_of(std::size_t i) const {
    // From the incidence table when it is the list's (during a step), a search otherwise.
    if (incidence_valid_ && incidence_.first_pair_of(incidence_.disks()) == bonds_.size() &&
        i <= incidence_.disks())
        return incidence_.first_pair_of(i);
    return static_cast<std::size_t>(
        std::lower_bound(bonds_.begin(), bonds_.end(), i,
                         [](const Bond &b, std::size_t disk) { return b.i < disk; }) -
        bonds_.begin());
}

void BondNetwork::compact() const {
    if (dead_count_ == 0)
        return;
    std::size_t w = 0;
    for (std::size_t k = 0; k < bonds_.size(); ++k)
        if (!dead_[k])
            bonds_[w++] = bonds_[k];
    bonds_.resize(w);
    dead_.assign(w, 0);
    dead_count_ = 0;
    incidence_valid_ = false;
}

void BondNetwork::build_incidence(std::size_t n) {
    compact();
    incidence_.build(
        n, bonds_.size(), [&](std::size_t k) { return bonds_[k].i; },
        [&](std::size_t k) { return bonds_[k].j; });
    incidence_valid_ = true;
}

void BondNetwork::restore(std::vector<Bond> bonds, const BondLaw &law, std::size_t formed_count,
                          const BreakCounts &breaks, std::vector<double> theta_ref,
                          std::vector<BondLaw> pair_laws, std::uint32_t materials) {
    swap_in(bonds, theta_ref, law, formed_count, breaks, std::move(pair_laws), materials);
}

void BondNetwork::swap_in(std::vector<Bond> &bonds, std::vector<double> &theta_ref,
                          const BondLaw &law, std::size_t formed_count, const BreakCounts &breaks,
                          std::vector<BondLaw> pair_laws, std::uint32_t materials) {
    std::swap(bonds_, bonds);
    pair_laws_ = std::move(pair_laws);
    materials_ = materials;
    std::swap(theta_ref_, theta_ref);
    // The canonical order, whatever order they came in: forces are summed in this order.
    std::sort(bonds_.begin(), bonds_.end(),
              [](const Bond &a, const Bond &b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    law_ = law;
    dead_.assign(bonds_.size(), 0);
    dead_count_ = 0;
    incidence_valid_ = false; // rebuilt for the disks at the next compute
    formed_ = true;
    formed_count_ = formed_count;
    breaks_ = breaks;
}

} // namespace mdem
