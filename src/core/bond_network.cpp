#include "core/bond_network.hpp"

#include <algorithm>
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

std::size_t BondNetwork::form(const ParticleStore &p, const BondLaw &law) {
    law_ = law;
    search_.find(p, law.dcr1, 0.0, candidates_);
    bonds_.clear();
    for (const IndexPair &c : candidates_) {
        if (p.fixed[c.i] || p.fixed[c.j])
            continue; // the floor's grains are not soil
        const double dx = p.x[c.j] - p.x[c.i];
        const double dz = p.z[c.j] - p.z[c.i];
        const double len = std::sqrt(dx * dx + dz * dz);
        if (len == 0.0)
            continue;
        bonds_.push_back({c.i, c.j, dx, dz, len});
    }
    broken_.assign(bonds_.size(), 0);
    formed_ = true;
    formed_count_ = bonds_.size();
    tension_ = shear_ = 0;
    return bonds_.size();
}

void BondNetwork::rereference(const ParticleStore &p) {
    for (Bond &b : bonds_) {
        b.dx = p.x[b.j] - p.x[b.i];
        b.dz = p.z[b.j] - p.z[b.i];
        b.dlen = std::sqrt(b.dx * b.dx + b.dz * b.dz);
    }
}

void BondNetwork::compute(ParticleStore &p, double time, bool breakable,
                          std::vector<CrackEvent> &events) {
    bool any_broken = false;
    for (std::size_t k = 0; k < bonds_.size(); ++k) {
        const Bond &b = bonds_[k];
        const double bx = p.x[b.j] - p.x[b.i]; // eq. 4
        const double bz = p.z[b.j] - p.z[b.i];
        const BondLaw::Result f = law_.evaluate(bx, bz, b.dx, b.dz, b.dlen);
        if (breakable && f.broken != BreakMode::none) {
            broken_[k] = 1;
            any_broken = true;
            const double blen = std::sqrt(bx * bx + bz * bz);
            events.push_back({time, p.id[b.i], p.id[b.j], 0.5 * (p.x[b.i] + p.x[b.j]),
                              0.5 * (p.z[b.i] + p.z[b.j]), bx / blen, bz / blen, f.broken});
            (f.broken == BreakMode::tension ? tension_ : shear_) += 1;
            continue;
        }
        p.fx[b.i] += f.fx;
        p.fz[b.i] += f.fz;
        p.fx[b.j] -= f.fx;
        p.fz[b.j] -= f.fz;
    }
    if (!any_broken)
        return;
    // Stage boundary: drop the broken bonds, keeping the order of the rest.
    std::size_t w = 0;
    for (std::size_t k = 0; k < bonds_.size(); ++k)
        if (!broken_[k])
            bonds_[w++] = bonds_[k];
    bonds_.resize(w);
    broken_.assign(w, 0);
}

void BondNetwork::restore(std::vector<Bond> bonds, const BondLaw &law, std::size_t formed_count,
                          std::size_t tension, std::size_t shear) {
    bonds_ = std::move(bonds);
    // The canonical order, whatever order they came in: forces are summed in this order.
    std::sort(bonds_.begin(), bonds_.end(),
              [](const Bond &a, const Bond &b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    law_ = law;
    broken_.assign(bonds_.size(), 0);
    formed_ = true;
    formed_count_ = formed_count;
    tension_ = tension;
    shear_ = shear;
}

} // namespace mdem
