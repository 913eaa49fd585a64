// ContactLaw is the primary structure of the paper: a linear spring-dashpot in the normal
// direction with a no-tension joint, and an incremental linear spring-dashpot in the
// tangential direction capped by a Coulomb slider. It is a value type with a pure force
// function: no particle storage, no neighbour loop, no I/O.
#pragma once

#include "core/simd.hpp"

#include <cmath>

namespace mdem {

// Damping ratio zeta of the normal dashpot, c_n = 2 zeta sqrt(m* k_n), that makes a head-on
// collision rebound with restitution e under the no-tension clamp (the contact ends when the
// normal force reaches zero, before the overlap does). Closed form of Schwager and Poeschel
// (2007), for zeta < 1: e = exp(-zeta / w * atan2(2 zeta w, 2 zeta^2 - 1)), w = sqrt(1 -
// zeta^2); for zeta > 1 the hyperbolic counterpart. Inverted here by bisection.
// e in (0, 1]; e = 1 gives 0.
double damping_ratio_for_restitution(double e);
// The forward map of the above, for zeta >= 0.
double restitution_for_damping_ratio(double zeta);
// The same for an unclamped dashpot (the textbook -ln e / sqrt(pi^2 + ln^2 e)).
double damping_ratio_unclamped(double e);

struct ContactLaw {
    double kn = 6.0e6;                   // normal spring, N/m (per metre of cylinder length)
    double ks = 1.5e6;                   // tangential spring, N/m
    double mu = 0.0;                     // Coulomb friction coefficient tan(phi)
    double zeta = 0.0;                   // damping ratio of both dashpots
    double sqrt_kn = 0.0, sqrt_ks = 0.0; // derived once

    static ContactLaw make(double kn, double ks, double friction_deg, double restitution);

    // Normal damping coefficient for effective mass meff (kg): N s/m.
    double cn(double meff) const { return 2.0 * zeta * sqrt_kn * std::sqrt(meff); }
    double ct(double meff) const { return 2.0 * zeta * sqrt_ks * std::sqrt(meff); }

    struct Force {
        double fn; // normal force, >= 0, pushes the two bodies apart (N)
        double ft; // tangential force on the first body along t (N); the second gets -ft
    };

    // One evaluation for a pair in contact (delta > 0). vn: normal relative velocity of the
    // second body with respect to the first, positive when separating (m/s); vt: tangential
    // relative velocity at the contact point along t (m/s); meff: effective mass (kg);
    // s: the tangential spring's force (N), the contact history, updated in place.
    Force evaluate(double delta, double vn, double vt, double meff, double dt, double &s) const {
        return evaluate_sqrt_meff(delta, vn, vt, std::sqrt(meff), dt, s);
    }
    // The same with sqrt(meff) given (kept per pair by the caller). Vectorised: both clamps
    // as selects, with no branch, for a loop of contacts that the compiler vectorises
    // (World::contact_slots); scalar code runs faster with the branches, which are
    // predicted. The same bits either way.
    template <bool Vectorised = false>
    Force evaluate_sqrt_meff(double delta, double vn, double vt, double sq, double dt,
                             double &s) const {
        double fn = kn * delta - 2.0 * zeta * sqrt_kn * sq * vn;
        if constexpr (Vectorised)
            fn = masked(fn, mask_if(!(fn < 0.0)));
        else if (fn < 0.0)
            fn = 0.0; // no-tension joint
        s += ks * vt * dt;
        double ft = s + 2.0 * zeta * sqrt_ks * sq * vt;
        const double limit = mu * fn;
        // Coulomb slider: beyond the limit the spring holds the sliding force.
        if constexpr (Vectorised) {
            const std::uint64_t slides = mask_if(std::abs(ft) > limit);
            ft = select(slides, std::copysign(limit, ft), ft);
            s = select(slides, ft, s);
        } else if (std::abs(ft) > limit) {
            ft = std::copysign(limit, ft);
            s = ft;
        }
        return {fn, ft};
    }
};

} // namespace mdem
