// Measures of a deposit that users compare with the paper: the runout along the floor and
// the slope angle of the free surface. Pure functions of the disks; no I/O.
#pragma once

#include "core/particle_store.hpp"

#include <cstddef>
#include <vector>

namespace mdem {

// The largest x reached by the edge of a disk resting on the floor: over mobile, active
// disks whose lowest point is within half their radius of `floor_level` (m).
double runout(const ParticleStore &p, double floor_level = 0.0);

struct SurfaceFit {
    double angle_deg = 0.0;                 // slope of the free surface, positive falling to +x
    double x_from = 0.0, x_to = 0.0;        // fitted range (m)
    std::size_t points = 0;                 // surface columns in the fit
    double height_max = 0.0;                // highest surface point (m)
    std::vector<double> column_x, column_h; // the whole surface profile
};

// The free surface as the highest disk top in columns of width 2 * (mean radius), and a
// least-squares line through the columns right of the highest one whose height lies between
// 10 % and 90 % of the highest, up to the toe (the first column below 10 %).
// See docs/physics.md, "Deposit angle".
SurfaceFit deposit_angle(const ParticleStore &p, double floor_level = 0.0);

// The share of the mobile disks that have moved more than `threshold` (m) from their
// initial place (Fig. 11 of the paper shades them).
double displaced_fraction(const ParticleStore &p, double threshold);

} // namespace mdem
