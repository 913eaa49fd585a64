// The paper's section 3 (eqs. 17-29) against numbers worked by hand.
#include "core/parameters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace mdem {
namespace {

TEST(BondStiffness, FromThePWaveSpeedOfTheCliffText) {
    // rho 2000 kg/m^3, Vp 30 m/s: pi * 2000 * 900 / 4 = 1.41372e6 N/m (eq. 24); the
    // tolerance is half the last digit of the hand-worked figure.
    EXPECT_NEAR(bond_stiffness_from_wave_speed(2000.0, 30.0), 1.41372e6, 5.0);
    EXPECT_DOUBLE_EQ(bond_stiffness_from_wave_speed(2000.0, 30.0),
                     std::numbers::pi * 2000.0 * 900.0 / 4.0);
}

TEST(BondStiffness, FromTheSWaveSpeedOfTheCliffText) {
    // Vs 10 m/s: pi * 2000 * 100 / 4 = 1.5708e5 N/m (eq. 25).
    EXPECT_NEAR(bond_stiffness_from_wave_speed(2000.0, 10.0), 1.5708e5, 5.0);
    EXPECT_DOUBLE_EQ(bond_stiffness_from_wave_speed(2000.0, 10.0),
                     std::numbers::pi * 2000.0 * 100.0 / 4.0);
}

TEST(BondStiffness, IsIndependentOfTheRadiusAsEq21Says) {
    // k = m V^2 / dx^2 with m = pi r^2 rho (eq. 22), dx = 2 r (eq. 23), for any r.
    for (double r : {0.05, 0.1, 0.15, 2.0}) {
        const double m = std::numbers::pi * r * r * 2000.0;
        const double dx = 2.0 * r;
        EXPECT_NEAR(bond_stiffness_from_wave_speed(2000.0, 30.0), m * 900.0 / (dx * dx), 1e-6);
    }
}

TEST(WaveSpeed, GivesBackTheSpeedOfTheStiffness) {
    for (double v : {0.5, 10.0, 30.0, 250.0, 3000.0}) {
        const double k = bond_stiffness_from_wave_speed(2500.0, v);
        EXPECT_NEAR(wave_speed_from_bond_stiffness(2500.0, k), v, 1e-12 * v);
    }
}

TEST(WaveSpeed, OfTable1SpringsIsNear28And25MetresPerSecond) {
    // sqrt(4 * 1.2e6 / (pi * 2000)) = 27.64 m/s; sqrt(4 * 1.0e6 / (pi * 2000)) = 25.23 m/s:
    // Table 1's k_cs does not give the text's Vs = 10 m/s.
    EXPECT_NEAR(wave_speed_from_bond_stiffness(2000.0, 1.2e6), 27.640, 1e-3);
    EXPECT_NEAR(wave_speed_from_bond_stiffness(2000.0, 1.0e6), 25.231, 1e-3);
}

TEST(FrictionAngle, OfTan11DegreesIsAbout11Degrees) {
    // atan(0.194) = 10.978 deg (eq. 26).
    EXPECT_NEAR(friction_angle_deg_from_mu(0.194), 10.98, 5e-3);
    EXPECT_NEAR(friction_angle_deg_from_mu(std::tan(11.0 * std::numbers::pi / 180.0)), 11.0, 1e-12);
    EXPECT_DOUBLE_EQ(friction_angle_deg_from_mu(0.0), 0.0);
    EXPECT_NEAR(friction_angle_deg_from_mu(1.0), 45.0, 1e-12);
}

TEST(ContactLength, IsSqrt2RadiiForTheSquareDisposition) {
    EXPECT_NEAR(contact_length_per_radius(0.273), std::numbers::sqrt2, 1e-12); // eq. 28
}

TEST(ContactLength, IsOneRadiusForTheHexagonalDisposition) {
    EXPECT_NEAR(contact_length_per_radius(0.103), 1.0, 1e-12); // eq. 29
}

TEST(ContactLength, IsLinearInTheVoidRatioBetweenAndBeyond) {
    EXPECT_NEAR(contact_length_per_radius(0.188), (1.0 + std::numbers::sqrt2) / 2.0, 1e-12);
    // Extrapolated by the same slope (sqrt 2 - 1) / 0.17 per unit of e.
    const double slope = (std::numbers::sqrt2 - 1.0) / 0.17;
    EXPECT_NEAR(contact_length_per_radius(0.358), std::numbers::sqrt2 + slope * 0.085, 1e-12);
    EXPECT_NEAR(contact_length_per_radius(0.05), 1.0 - slope * 0.053, 1e-12);
    EXPECT_GT(contact_length_per_radius(1e-9), 0.0);
}

TEST(BondStrength, OfTenKilopascalsOnTheSquareDisposition) {
    // a = sqrt 2 * 0.1 m * 1 m, C_DEM = a c = 0.141421 m^2 * 1e4 Pa = 1414.2 N (eq. 27).
    EXPECT_NEAR(bond_strength(10.0e3, 0.1, 0.273), 1414.2, 0.05);
    EXPECT_NEAR(bond_strength(10.0e3, 0.1, 0.103), 1000.0, 1e-9);
}

TEST(DeriveBondParameters, GivesAllOfSection3AtOnce) {
    const DerivedBondParameters d =
        derive_bond_parameters(2000.0, 30.0, 10.0, 0.194, 10.0e3, 0.1, 0.273);
    EXPECT_NEAR(d.kcn, 1.41372e6, 5.0);
    EXPECT_NEAR(d.kcs, 1.5708e5, 5.0);
    EXPECT_NEAR(d.friction_deg, 10.98, 5e-3);
    EXPECT_NEAR(d.contact_length, 0.1 * std::numbers::sqrt2, 1e-12);
    EXPECT_NEAR(d.cohesion, 1414.2, 0.05);
}

TEST(DeriveBondParameters, AcceptsNoFriction) {
    EXPECT_DOUBLE_EQ(derive_bond_parameters(2000.0, 30.0, 10.0, 0.0, 1.0, 0.1, 0.2).friction_deg,
                     0.0);
}

// The message of the std::invalid_argument that f throws ("" when it does not).
template <class F> std::string refusal(F f) {
    try {
        f();
    } catch (const std::invalid_argument &e) {
        return e.what();
    }
    return "";
}

TEST(DeriveBondParameters, RefusesBadInputNamingTheParameter) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    auto derive = [](double rho, double vp, double vs, double mu, double c, double r, double e) {
        return [=] { derive_bond_parameters(rho, vp, vs, mu, c, r, e); };
    };
    EXPECT_EQ(refusal(derive(2000, -3, 10, 0.2, 1e4, 0.1, 0.273)), "vp: must be > 0 (got -3)");
    EXPECT_EQ(refusal(derive(0, 30, 10, 0.2, 1e4, 0.1, 0.273)).rfind("rho:", 0), 0u);
    EXPECT_EQ(refusal(derive(2000, 30, 0, 0.2, 1e4, 0.1, 0.273)).rfind("vs:", 0), 0u);
    EXPECT_EQ(refusal(derive(2000, 30, 10, -0.1, 1e4, 0.1, 0.273)), "mu: must be >= 0 (got -0.1)");
    EXPECT_EQ(refusal(derive(2000, 30, 10, 0.2, 0, 0.1, 0.273)).rfind("cohesion:", 0), 0u);
    EXPECT_EQ(refusal(derive(2000, 30, 10, 0.2, 1e4, -0.1, 0.273)).rfind("radius:", 0), 0u);
    EXPECT_EQ(refusal(derive(2000, 30, 10, 0.2, 1e4, 0.1, 0)).rfind("void_ratio:", 0), 0u);
    EXPECT_EQ(refusal(derive(2000, nan, 10, 0.2, 1e4, 0.1, 0.273)).rfind("vp:", 0), 0u);
    EXPECT_EQ(refusal(derive(2000, 30, inf, 0.2, 1e4, 0.1, 0.273)), "vs: must be finite (got inf)");
}

TEST(SectionThreeFunctions, RefuseBadInput) {
    EXPECT_THROW(bond_stiffness_from_wave_speed(-1.0, 30.0), std::invalid_argument);
    EXPECT_THROW(bond_stiffness_from_wave_speed(2000.0, 0.0), std::invalid_argument);
    EXPECT_THROW(wave_speed_from_bond_stiffness(2000.0, -1.0), std::invalid_argument);
    EXPECT_THROW(friction_angle_deg_from_mu(-0.5), std::invalid_argument);
    EXPECT_THROW(contact_length_per_radius(0.0), std::invalid_argument);
    EXPECT_THROW(contact_length_per_radius(-0.2), std::invalid_argument);
    EXPECT_THROW(bond_strength(0.0, 0.1, 0.273), std::invalid_argument);
    EXPECT_THROW(bond_strength(1e4, 0.0, 0.273), std::invalid_argument);
}

} // namespace
} // namespace mdem
