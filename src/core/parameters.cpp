#include "core/parameters.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace mdem {

namespace {

std::string shown(double v) {
    std::array<char, 64> buf{};
    const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    return std::string(buf.data(), result.ptr);
}

void require_finite(const char *name, double v) {
    if (!std::isfinite(v))
        throw std::invalid_argument(std::string(name) + ": must be finite (got " + shown(v) + ")");
}

void require_positive(const char *name, double v) {
    require_finite(name, v);
    if (!(v > 0.0))
        throw std::invalid_argument(std::string(name) + ": must be > 0 (got " + shown(v) + ")");
}

void require_non_negative(const char *name, double v) {
    require_finite(name, v);
    if (!(v >= 0.0))
        throw std::invalid_argument(std::string(name) + ": must be >= 0 (got " + shown(v) + ")");
}

} // namespace

double bond_stiffness_from_wave_speed(double rho, double v) {
    require_positive("rho", rho);
    require_positive("v", v);
    // eq. 21 with eqs. 22-23: k = m V^2 / dx^2 = pi r^2 rho V^2 / (2 r)^2.
    return std::numbers::pi * rho * v * v / 4.0;
}

double wave_speed_from_bond_stiffness(double rho, double k) {
    require_positive("rho", rho);
    require_positive("k", k);
    return std::sqrt(4.0 * k / (std::numbers::pi * rho));
}

double friction_angle_deg_from_mu(double mu) {
    require_non_negative("mu", mu);
    return std::atan(mu) * 180.0 / std::numbers::pi; // eq. 26
}

double contact_length_per_radius(double void_ratio) {
    require_positive("void_ratio", void_ratio);
    // The line through (0.103, 1) (eq. 29) and (0.273, sqrt 2) (eq. 28).
    const double slope =
        (std::numbers::sqrt2 - 1.0) / (square_void_ratio - hexagonal_void_ratio); // 1 / e
    const double a_over_r = 1.0 + slope * (void_ratio - hexagonal_void_ratio);
    if (!(a_over_r > 0.0))
        throw std::invalid_argument(
            "void_ratio: gives a contact length a / r <= 0 (got e = " + shown(void_ratio) + ")");
    return a_over_r;
}

double bond_strength(double cohesion, double radius, double void_ratio) {
    require_positive("cohesion", cohesion);
    require_positive("radius", radius);
    const double a = contact_length_per_radius(void_ratio) * radius * 1.0; // m * 1 m = m^2
    return a * cohesion;                                                   // eq. 27, N
}

DerivedBondParameters derive_bond_parameters(double rho, double vp, double vs, double mu,
                                             double cohesion_pa, double radius, double void_ratio) {
    require_positive("rho", rho);
    require_positive("vp", vp);
    require_positive("vs", vs);
    require_non_negative("mu", mu);
    require_positive("cohesion", cohesion_pa);
    require_positive("radius", radius);
    require_positive("void_ratio", void_ratio);
    DerivedBondParameters d;
    d.kcn = bond_stiffness_from_wave_speed(rho, vp); // eq. 24
    d.kcs = bond_stiffness_from_wave_speed(rho, vs); // eq. 25
    d.friction_deg = friction_angle_deg_from_mu(mu); // eq. 26
    d.contact_length = contact_length_per_radius(void_ratio) * radius;
    d.cohesion = bond_strength(cohesion_pa, radius, void_ratio); // eq. 27
    return d;
}

} // namespace mdem
