// The deposit measures on constructed piles whose answer is known.
#include "analysis/deposit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace mdem {
namespace {

// A hexagonal pile of disks of radius r under the line z = h0 - x tan(angle).
ParticleStore wedge(double angle_deg, double r) {
    ParticleStore p;
    const double t = std::tan(angle_deg * std::numbers::pi / 180.0);
    const double h0 = 3.0;
    for (int row = 0; row < 200; ++row) {
        const double z = r + row * r * std::sqrt(3.0);
        for (int col = 0; col < 400; ++col) {
            const double x = r + 2.0 * r * col + (row % 2) * r;
            if (z + r <= h0 - x * t)
                p.add(x, z, r, 2000.0);
        }
    }
    return p;
}

TEST(DepositAngle, RecoversTheSlopeOfAConstructedWedge) {
    for (double angle : {15.0, 30.0, 45.0}) {
        const ParticleStore p = wedge(angle, 0.05);
        const SurfaceFit fit = deposit_angle(p);
        // The surface is resolved to a disk diameter over a slope several metres long.
        EXPECT_NEAR(fit.angle_deg, angle, 1.5) << angle;
        EXPECT_GT(fit.points, 5U);
    }
}

TEST(Runout, IsTheFarthestEdgeOfADiskOnTheFloor) {
    ParticleStore p;
    p.add(1.0, 0.1, 0.1, 2000.0);
    p.add(4.0, 0.1, 0.1, 2000.0);
    p.add(9.0, 2.0, 0.1, 2000.0); // in flight: not on the floor
    EXPECT_DOUBLE_EQ(runout(p), 4.1);
}

TEST(DisplacedFraction, CountsTheDisksMovedFartherThanTheThreshold) {
    ParticleStore p;
    for (int k = 0; k < 4; ++k)
        p.add(1.0 + k, 0.1, 0.1, 2000.0);
    p.add(9.0, 0.0, 0.1, 2000.0);
    p.fix(4);        // a floor grain does not count
    p.x[1] += 0.049; // below the threshold
    p.z[2] += 0.051; // above it
    p.fix(3);        // lost, as the world leaves it: fixed and inactive,
    p.active[3] = 0; // and moved by definition
    EXPECT_DOUBLE_EQ(displaced_fraction(p, 0.05), 0.5);
}

} // namespace
} // namespace mdem
