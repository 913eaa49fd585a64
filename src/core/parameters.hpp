// The paper's section 3, "Decision of parameters", as pure functions: the bond springs of
// the secondary structure from the elastic wave speeds of the ground (eqs. 17-25), the
// friction angle from the friction coefficient (eq. 26) and the bond strength from the
// cohesion of the soil (eqs. 27-29). Inputs are checked (std::invalid_argument naming the
// parameter); nothing here prints or opens a file. Stiffnesses and forces are per metre of
// cylinder length, as everywhere in the 2-D model (the disks are unit-length cylinders).
#pragma once

namespace mdem {

// Spring constant of a bond that carries a wave of speed v (m/s) through disks of density
// rho (kg/m^3): k = pi rho V^2 / 4, in N/m. From the 1-D mass-spring chain, eq. 21,
// k / m = V^2 / dx^2, with m = pi r^2 rho (eq. 22) and dx = 2 r (eq. 23): the radius
// cancels. With V = Vp it is k_cn (eq. 24), with V = Vs it is k_cs (eq. 25).
double bond_stiffness_from_wave_speed(double rho, double v);

// The inverse of the above: the wave speed V = sqrt(4 k / (pi rho)) in m/s that a spring of
// k (N/m) between disks of density rho (kg/m^3) gives.
double wave_speed_from_bond_stiffness(double rho, double k);

// Friction angle phi = atan(mu) in degrees (eq. 26); mu >= 0 is the (dynamic) friction
// coefficient.
double friction_angle_deg_from_mu(double mu);

// The side a of the square contact plane between two unit-length cylinders, divided by the
// radius r, for a packing of void ratio e (dimensionless, > 0): sqrt(2) for the square
// disposition (e = 0.273, eq. 28), 1 for the hexagonal one (e = 0.103, eq. 29). The paper
// decides the other packings "in proportion to e"; a / r proportional to e itself cannot
// pass through both points, so we read it as the straight line in e through them,
//     a / r = 1 + (sqrt(2) - 1) (e - 0.103) / (0.273 - 0.103),
// interpolated between and extrapolated beyond. Throws std::invalid_argument for e <= 0
// or a result <= 0 (the line stays positive for every e > 0, so this is a guard).
double contact_length_per_radius(double void_ratio);

// The void ratios of the two dispositions of Fig. 6 (eqs. 28-29).
inline constexpr double square_void_ratio = 0.273;
inline constexpr double hexagonal_void_ratio = 0.103;

// Bond strength C_DEM = a c in N (eq. 27): c the cohesion (Pa), a the area of the contact
// plane, a = (a / r)(e) r times 1 m of cylinder length (m^2); r the radius in m.
double bond_strength(double cohesion, double radius, double void_ratio);

// The bond parameters of a scenario's [bonds] table, derived from the ground's properties.
struct DerivedBondParameters {
    double kcn = 0.0;            // N/m, normal bond spring, eq. 24
    double kcs = 0.0;            // N/m, tangential bond spring, eq. 25
    double friction_deg = 0.0;   // deg, phi = atan(mu), eq. 26
    double cohesion = 0.0;       // N, C_DEM = a c, eq. 27
    double contact_length = 0.0; // m, a (the side of the contact square), eqs. 28-29
};

// All of section 3 at once: rho (kg/m^3), vp and vs (m/s), mu (>= 0), cohesion_pa (Pa),
// radius (m) and void_ratio must be finite and > 0 (mu finite and >= 0); otherwise
// std::invalid_argument, its message naming the parameter, e.g. "vp: must be > 0 (got -3)".
DerivedBondParameters derive_bond_parameters(double rho, double vp, double vs, double mu,
                                             double cohesion_pa, double radius, double void_ratio);

} // namespace mdem
