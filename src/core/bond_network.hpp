// BondNetwork is the paper's secondary structure: a breakable spring between every near pair
// of disks (eq. 1), each remembering its vector d at formation (eq. 3) as its neutral length
// and direction. Forces follow eqs. 4-10 exactly (no torque); breaking follows eqs. 14-16 and
// is permanent. Bonds are stored flat, sorted by (i, j); a bond that breaks is flagged in the
// force pass and removed by compact() at the end of the stage, never mid-loop.
#pragma once

#include "core/incidence.hpp"
#include "core/particle_store.hpp"
#include "core/simd.hpp"
#include "mdem/records.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace mdem {

// The law of one bond: value type, parameters in SI units, pure functions.
struct BondLaw {
    double kcn = 1.2e6;   // normal spring, N/m (eq. 8)
    double kcs = 1.0e6;   // tangential spring, N/m (eq. 9)
    double dcr1 = 1.2;    // closeness coefficient (eq. 1)
    double dcr2 = 1.02;   // fracture strain coefficient (eq. 14)
    double c_dem = 1000;  // cohesion as a force, N (eqs. 15-16)
    double tan_phi = 0.0; // friction of the shear criterion (eq. 15)
    // false: eq. 7 as the paper, C_u = b - d against the fixed initial vector d (no torque).
    // true: d turns with the disks (d* below), so a rigid rotation loads nothing, and the
    // bond's force makes torques on both disks (angular momentum kept).
    bool corotational = false;

    static BondLaw make(double kcn, double kcs, double dcr1, double dcr2, double c_dem,
                        double friction_deg);

    struct Result {
        double fx, fz;    // force on I from J (N), eq. 10; J gets the opposite
        double en;        // signed normal force k_cn (|b| - |d|), N: > 0 in tension
        double es2;       // |e_cs|^2, N^2
        BreakMode broken; // the criterion met at this state, if any
    };

    // Eqs. 4-10 and 14-16 for the current relative vector b = x_j - x_i and the bond's d
    // (dx, dz: the neutral vector; dlen: the neutral length |d|).
    Result evaluate(double bx, double bz, double dx, double dz, double dlen) const {
        const double blen = std::sqrt(bx * bx + bz * bz);
        const double stretch = blen - dlen; // |b| - |d|
        const double s = stretch / blen;
        const double ux = s * bx; // C_un, eq. 6
        const double uz = s * bz;
        const double sx = (bx - dx) - ux; // C_us = C_u - C_un, eqs. 5, 7
        const double sz = (bz - dz) - uz;
        const double fx = kcn * ux + kcs * sx; // e_cn + e_cs, eqs. 8-10
        const double fz = kcn * uz + kcs * sz;
        const double en = kcn * stretch;
        // |e_cs|^2 against the strength squared (both sides >= 0): no square root per bond.
        const double es2 = kcs * kcs * (sx * sx + sz * sz);
        // Eq. 14, else eq. 15 in compression and eq. 16 in tension, with no branch: half the
        // bonds of a packing at rest are in compression, in no order a branch predictor could
        // learn, and a loop of bonds without branches is vectorised (bond_forces). The
        // friction term is masked (c_dem + 0.0 is c_dem); tension takes precedence.
        const unsigned compressed = stretch < 0.0;
        const double strength = c_dem + masked(std::abs(en) * tan_phi, mask_if(compressed != 0));
        const unsigned tension = blen >= dcr2 * dlen;
        const unsigned shear = es2 >= strength * strength;
        const unsigned shear_only = shear & ~tension & 1U;
        const auto mode =
            static_cast<BreakMode>(tension | (shear_only << 1U) | (shear_only & compressed));
        return {fx, fz, en, es2, mode};
    }
};

struct Bond {
    std::uint32_t i, j; // storage indices, i < j
    double dx, dz;      // d, the vector from I to J at formation (m), eq. 3
    double dlen;        // |d| (m)
};

// The corotational neutral vector of a bond: each disk carries its share of d, from its
// centre to the point that divides d in the ratio of the radii, and turns it with its own
// rotation since formation (cos and sin of the angles a_i, a_j):
//   d* = w_i R(a_i) d + w_j R(a_j) d,  w_i = r_i / (r_i + r_j).
// A rigid rotation of the pair by a turns b and d* alike, d* = R(a) d; with no rotation
// d* = d and the law is the paper's. Returns d* through dsx, dsz.
inline void corotated_neutral(double dx, double dz, double wi, double ci, double si, double cj,
                              double sj, double &dsx, double &dsz) {
    const double wj = 1.0 - wi;
    const double c = wi * ci + wj * cj;
    const double s = wi * si + wj * sj;
    dsx = c * dx - s * dz;
    dsz = s * dx + c * dz;
}

class BondNetwork {
public:
    // Forms a bond between every pair of mobile disks with (r_i + r_j) dcr1 >= R_ij (eq. 1),
    // replacing any existing bonds. Returns the number formed. With `materials` > 1, each
    // bond's law is that of its disks' materials, pair_laws[m_i * materials + m_j]
    // (core/materials.hpp): fixed when it forms, since a disk's material never changes.
    std::size_t form(const ParticleStore &p, const BondLaw &law,
                     std::vector<BondLaw> pair_laws = {}, std::uint32_t materials = 0);
    // Sets every bond's d to the current relative vector (and, corotational, the disks'
    // reference rotations to their current ones): the network becomes passive again.
    void rereference(const ParticleStore &p);
    // Counts the bonds there are now as the bonds formed, and no breaks: a stabilising stage's
    // breaks are not the run's.
    void start_counting();

    // Adds the bond forces to p.fx, p.fz (and, corotational, torques to p.torque); appends a
    // CrackEvent for each bond that breaks at this state. A broken bond exerts no force from the
    // step it breaks on; it stays in the list, marked, until the list is next read (bonds()), which
    // removes it. With `breakable` false, nothing breaks (stabilising stages).
    void compute(ParticleStore &p, double time, bool breakable, std::vector<CrackEvent> &events);
    // compute() in pieces, for a caller that runs them on its own threads and sums each
    // disk's bonds with its contacts: begin_step once; then, corotational law only, angles()
    // for every range of disks, and a barrier; then forces() for every range of bonds, each
    // range by one thread t; then end_step once, which appends the breaks to `events` in bond
    // order (whichever thread found them); then add_forces, per disk, adds disk i's bond
    // forces (and, corotational, torques) in bond order.
    void begin_step(std::size_t disks, int threads);
    void angles(const ParticleStore &p, std::size_t begin, std::size_t end);
    void forces(const ParticleStore &p, std::size_t begin, std::size_t end, bool breakable,
                double time, int thread);
    void end_step(std::vector<CrackEvent> &events);
    // The first bond whose first disk is i or after, in the list as it stands (broken bonds
    // awaiting removal included: the ranges of forces() are within it).
    std::size_t first_bond_of(std::size_t i) const;
    void add_forces(std::size_t i, double &fx, double &fz, double &tq) const {
        // A broken or dead bond's slot holds zeros, which leave the sums as they were.
        incidence_.add_forces(i, fx_.data(), fz_.data(), fx, fz,
                              [&](std::uint32_t k, std::uint32_t s) {
                                  if (law_.corotational)
                                      tq += tq_[2 * std::size_t{k} + s];
                              });
    }

    // The intact bonds, sorted by (i, j).
    const std::vector<Bond> &bonds() const {
        compact();
        return bonds_;
    }
    const BondLaw &law() const { return law_; }
    // The law of bond b (that of its disks' materials in a zoned world, law() otherwise).
    const BondLaw &law_of(const ParticleStore &p, const Bond &b) const {
        return materials_ > 1
                   ? pair_laws_[std::size_t{p.material[b.i]} * materials_ + p.material[b.j]]
                   : law_;
    }
    // Zoned: the laws of each pair of materials, and the number of materials (0 otherwise).
    const std::vector<BondLaw> &pair_laws() const { return pair_laws_; }
    std::uint32_t materials() const { return materials_; }
    bool formed() const { return formed_; }
    std::size_t formed_count() const { return formed_count_; }
    // Breaks so far by branch; shear_breaks() is both shear branches.
    std::size_t tension_breaks() const { return breaks_[0]; }
    std::size_t shear_stretched_breaks() const { return breaks_[1]; }
    std::size_t shear_compressed_breaks() const { return breaks_[2]; }
    std::size_t shear_breaks() const { return breaks_[1] + breaks_[2]; }
    // The counts by branch, in the order of BreakMode (tension, shear_stretched,
    // shear_compressed).
    using BreakCounts = std::array<std::size_t, 3>;
    const BreakCounts &break_counts() const { return breaks_; }

    // Each disk's rotation when the bonds were formed or re-referenced (corotational law
    // only; empty otherwise): the angles a_i of d* are theta_i minus these.
    const std::vector<double> &theta_ref() const { return theta_ref_; }

    // Restores a saved network (checkpoints, tests).
    void restore(std::vector<Bond> bonds, const BondLaw &law, std::size_t formed_count,
                 const BreakCounts &breaks, std::vector<double> theta_ref = {},
                 std::vector<BondLaw> pair_laws = {}, std::uint32_t materials = 0);
    // The same, the network taking the contents of `bonds` and `theta_ref` and leaving its
    // old ones there (their memory kept for a caller that restores again and again).
    void swap_in(std::vector<Bond> &bonds, std::vector<double> &theta_ref, const BondLaw &law,
                 std::size_t formed_count, const BreakCounts &breaks,
                 std::vector<BondLaw> pair_laws = {}, std::uint32_t materials = 0);

private:
    void build_incidence(std::size_t n);
    // Removes the broken bonds, keeping the order of the rest. Removing them when the list
    // is read rather than at every break saves rebuilding the incidence table each step of
    // a fracturing run; results do not depend on when it happens, since a broken bond adds
    // nothing to any sum.
    void compact() const;
    void set_theta_ref(const ParticleStore &p);
    // A break found by a thread, with the bond's place in the list.
    struct IndexedEvent {
        std::size_t bond;
        CrackEvent event;
    };
    template <bool Corotational, bool Zoned>
    void bond_forces(const ParticleStore &p, std::size_t begin, std::size_t end, bool breakable,
                     double time, std::vector<IndexedEvent> &events);
    BondLaw law_;
    std::vector<BondLaw> pair_laws_; // zoned: the laws of each pair of materials
    std::uint32_t materials_ = 0;
    mutable std::vector<Bond> bonds_;
    mutable std::vector<std::uint8_t> dead_; // 1: broken, awaiting removal
    mutable std::size_t dead_count_ = 0;
    mutable bool incidence_valid_ = false;
    // Each bond's force this step.
    std::vector<double> fx_, fz_;
    // The breaks of this step found by each thread (each in bond order within a chunk of
    // disks), and all of them joined in bond order by end_step.
    std::vector<std::vector<IndexedEvent>> thread_events_;
    std::vector<IndexedEvent> joined_events_;
    // Corotational law: the reference rotations, each disk's cos and sin of its rotation
    // since then (this step), each bond's torque b x F on the pair (N m).
    std::vector<double> theta_ref_, cos_a_, sin_a_, tq_;
    Incidence incidence_;
    bool formed_ = false;
    std::size_t formed_count_ = 0;
    BreakCounts breaks_{};
};

} // namespace mdem
