// Assemblies: the radius distribution, gravity deposition to a height or a count, lattices.
#include "scenario/builder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace mdem {
namespace {

TEST(Packing, RadiiFollowTheTruncatedNormalDistribution) {
    RadiusSpec spec; // Table 1: mean 0.10, std 0.015, clipped to [0.05, 0.15]
    const std::size_t n = 20000;
    const auto r = sample_radii(spec, n, 3);
    ASSERT_EQ(r.size(), n);
    double s = 0, s2 = 0;
    for (double v : r) {
        ASSERT_GE(v, spec.min);
        ASSERT_LE(v, spec.max);
        s += v;
        s2 += v * v;
    }
    const double mean = s / n;
    const double sd = std::sqrt(s2 / n - mean * mean);
    // Symmetric truncation at +-a sigma keeps the mean and scales the variance by
    // 1 - 2 a phi(a) / (2 Phi(a) - 1); here a = 3.33, a factor 0.9948 on the std.
    const double a = (spec.max - spec.mean) / spec.std;
    const double phi = std::exp(-0.5 * a * a) / std::sqrt(2.0 * std::numbers::pi);
    const double sd_truncated =
        spec.std * std::sqrt(1.0 - 2.0 * a * phi / std::erf(a / std::numbers::sqrt2));
    // Four standard errors of the sample mean and of the sample standard deviation.
    EXPECT_NEAR(mean, spec.mean, 4.0 * spec.std / std::sqrt(double(n)));
    EXPECT_NEAR(sd, sd_truncated, 4.0 * spec.std / std::sqrt(2.0 * double(n)));
    // Seeded: the same seed gives the same radii.
    EXPECT_EQ(sample_radii(spec, 100, 3), std::vector<double>(r.begin(), r.begin() + 100));
}

double area(const Assembly &a) {
    double s = 0;
    for (double r : a.r)
        s += std::numbers::pi * r * r;
    return s;
}

TEST(Packing, GravityDepositionFillsTheBoxToTheHeightAtRest) {
    Scenario s;
    s.packing.width = 3.0;
    s.packing.height = 1.0;
    const Assembly a = make_assembly(s);
    double top = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_LE(a.z[i], s.packing.height);
        // Disks at rest press into the side walls by their contact overlap, far below 2 % r.
        EXPECT_GE(a.x[i] - a.r[i], -0.02 * a.r[i]);
        EXPECT_LE(a.x[i] + a.r[i], s.packing.width + 0.02 * a.r[i]);
        top = std::max(top, a.z[i] + a.r[i]);
    }
    // A random packing of polydisperse disks: packing fraction near 0.82 (centres at or
    // below the height, so the area is counted against width * height).
    EXPECT_LT(top, s.packing.height + s.packing.radius.max);
    const double fraction = area(a) / (s.packing.width * s.packing.height);
    EXPECT_GT(fraction, 0.75);
    EXPECT_LT(fraction, 0.88);
    // Reproducible.
    const Assembly b = make_assembly(s);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.z, b.z);
}

TEST(Packing, CountFixesTheNumberOfDisks) {
    Scenario s;
    s.packing.width = 2.0;
    s.packing.count = 60;
    const Assembly a = make_assembly(s);
    EXPECT_EQ(a.size(), 60U);
}

TEST(Packing, SquareAndHexLatticesHaveTheirSpacing) {
    Scenario s;
    s.packing.width = 1.0;
    s.packing.height = 0.6;
    s.packing.method = "square";
    const Assembly sq = make_assembly(s);
    EXPECT_EQ(sq.size(), 5U * 3U); // 0.2 m spacing: 5 columns, 3 rows
    EXPECT_NEAR(sq.x[1] - sq.x[0], 0.2, 1e-12);
    EXPECT_NEAR(sq.z[5] - sq.z[0], 0.2, 1e-12);
    s.packing.method = "hex";
    const Assembly hx = make_assembly(s);
    EXPECT_NEAR(hx.z[5] - hx.z[0], 0.2 * std::sqrt(3.0) / 2.0, 1e-12);
    EXPECT_NEAR(hx.x[5] - hx.x[0], 0.1, 1e-12);
}

} // namespace
} // namespace mdem

namespace mdem {
namespace {

// The banks: a slope cut through the lower right corner keeps the disks under it. For a
// packing of uniform density the kept share is the kept area, 1 - H / (2 W tan(alpha)),
// up to a strip one disk wide along the slope (length H / sin(alpha)).
TEST(Cut, BanksKeepTheShareOfTheCliffUnderTheirSlope) {
    Scenario s;
    s.packing.method = "file";
    s.packing.file = std::string(MDEM_SOURCE_DIR) + "/examples/cliff_packing.csv";
    s.box.floor = "rough";
    const Assembly cliff = make_assembly(s);
    const double w = 10.0, h = 3.0;
    for (const double angle : {45.0, 30.0}) {
        s.cut.angle_deg = angle;
        const BuiltWorld b = build_world(s, cliff);
        const double kept = static_cast<double>(b.world.particles.mobile_count()) /
                            static_cast<double>(cliff.size());
        const double t = std::tan(angle * std::numbers::pi / 180.0);
        const double expected = 1.0 - h / (2.0 * w * t);
        const double strip = 2.0 * 0.1 * (h / std::sin(angle * std::numbers::pi / 180.0)) / (w * h);
        EXPECT_NEAR(kept, expected, strip) << angle;
    }
}

} // namespace
} // namespace mdem
