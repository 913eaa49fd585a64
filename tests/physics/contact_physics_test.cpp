// Validations of the primary structure against analytic answers: collisions, resting and
// sliding on the floor, inclines, rolling, energy conservation, the stability limit.
// Every tolerance is derived from the time step or from a neglected term named beside it.
#include "core/contact_law.hpp"
#include "core/threads.hpp"
#include "core/world.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace mdem {
namespace {

constexpr double pi = std::numbers::pi;

WorldDef open_space(double dt, double restitution, double friction_deg) {
    WorldDef d;
    d.dt = dt;
    d.gx = 0.0;
    d.gz = 0.0;
    d.contact = ContactLaw::make(6.0e6, 1.5e6, friction_deg, restitution);
    d.box.left = d.box.right = d.box.bottom = false;
    return d;
}

// Two equal disks meet head on; returns {contact duration, restitution}.
std::pair<double, double> head_on(double dt, double restitution) {
    World w(open_space(dt, restitution, 11.0));
    const double v = 1.0;
    w.particles.add(-0.2, 0.5, 0.1, 2000.0, v, 0.0);
    w.particles.add(0.2 - 1e-9, 0.5, 0.1, 2000.0, -v, 0.0);
    w.initialise();
    double t_start = -1.0, t_end = -1.0;
    for (int k = 0; k < 200000 && t_end < 0.0; ++k) {
        w.step();
        const bool touching = w.particles.x[1] - w.particles.x[0] < 0.2;
        if (touching && t_start < 0.0)
            t_start = w.time();
        // The contact ends when the force vanishes, so test the force, not the overlap.
        if (t_start >= 0.0 && w.particles.vx[0] < 0.0 && std::abs(w.particles.fx[0]) == 0.0)
            t_end = w.time();
    }
    const double e = (w.particles.vx[1] - w.particles.vx[0]) / (2.0 * v);
    return {t_end - t_start, e};
}

TEST(ContactLaw, ClampedDampingRatioGivesTheRequestedRestitution) {
    for (double e : {0.01, 0.1, 0.135, 0.2, 0.5, 0.9, 1.0}) {
        const double zeta = damping_ratio_for_restitution(e);
        EXPECT_NEAR(restitution_for_damping_ratio(zeta), e, 1e-12) << e;
    }
    // The textbook ratio, used with the no-tension clamp, rebounds much faster than asked.
    EXPECT_NEAR(restitution_for_damping_ratio(damping_ratio_unclamped(0.2)), 0.32, 0.01);
}

// The law's two forms, with branches and with selects (for vectorised loops), give the same
// bits: in tension (the clamp, also at -0.0), in compression, sticking and sliding either way,
// with a history of either sign.
TEST(ContactLaw, SelectsGiveTheBitsOfTheBranches) {
    const ContactLaw law = ContactLaw::make(6e6, 1.5e6, 30.0, 0.3);
    const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
    int slid = 0, clamped = 0;
    for (double delta : {-0.0, 0.0, 1e-6, 1e-4, 1e-3})
        for (double vn : {-2.0, -0.1, 0.0, -0.0, 0.1, 2.0, 50.0})
            for (double vt : {-3.0, -1e-3, 0.0, 1e-3, 3.0})
                for (double s0 : {-2e3, -10.0, 0.0, -0.0, 10.0, 2e3}) {
                    double sb = s0, sv = s0;
                    const auto b = law.evaluate_sqrt_meff<false>(delta, vn, vt, 3.0, 2e-4, sb);
                    const auto v = law.evaluate_sqrt_meff<true>(delta, vn, vt, 3.0, 2e-4, sv);
                    EXPECT_EQ(bits(b.fn), bits(v.fn)) << delta << " " << vn;
                    EXPECT_EQ(bits(b.ft), bits(v.ft)) << delta << " " << vn << " " << vt;
                    EXPECT_EQ(bits(sb), bits(sv)) << delta << " " << vn << " " << vt << " " << s0;
                    // Sliding resets the spring to the slider's force.
                    slid += sb != s0 + law.ks * vt * 2e-4 ? 1 : 0;
                    clamped += b.fn == 0.0 && delta > 0.0 ? 1 : 0;
                }
    EXPECT_GT(slid, 0);
    EXPECT_GT(clamped, 0);
}

TEST(Collision, UndampedHeadOnContactLastsPiSqrtMeffOverKn) {
    const double m = pi * 0.01 * 2000.0;
    const double expected = pi * std::sqrt(0.5 * m / 6.0e6);
    for (double dt : {2e-5, 1e-5}) {
        const auto [duration, e] = head_on(dt, 1.0);
        // Start and end are each detected within one step.
        EXPECT_NEAR(duration, expected, 2.0 * dt) << dt;
        // Symplectic Euler: restitution error of order (omega dt)^2 per collision.
        const double wdt = std::sqrt(6.0e6 / (0.5 * m)) * dt;
        EXPECT_NEAR(e, 1.0, wdt + 4.0 * wdt * wdt) << dt;
    }
}

TEST(Collision, DampedHeadOnReboundsWithTheGivenRestitution) {
    const double m = pi * 0.01 * 2000.0;
    const double omega = std::sqrt(6.0e6 / (0.5 * m));
    const double dt = 2e-5;
    const double coarse = head_on(dt, 0.2).second;
    const double fine = head_on(0.5 * dt, 0.2).second;
    // A first-order scheme: the error halves with dt ...
    EXPECT_NEAR((fine - 0.2) / (coarse - 0.2), 0.5, 0.05);
    // ... and Richardson extrapolation removes it to second order in omega dt.
    const double wdt = omega * dt;
    EXPECT_NEAR(2.0 * fine - coarse, 0.2, wdt * wdt);
    // Even the coarse step stays within omega dt of the target.
    EXPECT_NEAR(coarse, 0.2, wdt);
}

WorldDef on_floor(double dt, double restitution, double friction_deg) {
    WorldDef d = open_space(dt, restitution, friction_deg);
    d.gz = -9.81;
    d.box.bottom = true;
    d.box.width = 10.0;
    d.box.floor_length = 100.0;
    return d;
}

TEST(Floor, DroppedDiskReboundsWithRestitution) {
    const double dt = 1e-5, r = 0.1, v0 = 5.0;
    World w(on_floor(dt, 0.2, 11.0));
    w.particles.add(5.0, r + 1e-6, r, 2000.0, 0.0, -v0);
    w.initialise();
    bool touched = false;
    double v_out = 0.0;
    for (int k = 0; k < 100000; ++k) {
        w.step();
        if (w.particles.fz[0] != 0.0)
            touched = true;
        if (touched && w.particles.fz[0] == 0.0) {
            v_out = w.particles.vz[0];
            break;
        }
    }
    const double m = pi * r * r * 2000.0;
    const double tc = pi * std::sqrt(m / 6.0e6); // contact lasts at most the undamped half period
    // Gravity takes away up to g tc of the rebound; the scheme adds O(omega dt).
    const double tol = 9.81 * tc / v0 + 0.2 * std::sqrt(6.0e6 / m) * dt;
    EXPECT_NEAR(v_out / v0, 0.2, tol);
}

TEST(Floor, RestingDiskSettlesAtOverlapMgOverKn) {
    const double r = 0.1;
    World w(on_floor(1e-4, 0.2, 11.0));
    w.particles.add(5.0, r, r, 2000.0);
    w.initialise();
    for (int k = 0; k < 20000; ++k)
        w.step();
    const double m = pi * r * r * 2000.0;
    const double overlap = r - w.particles.z[0];
    EXPECT_NEAR(overlap, m * 9.81 / 6.0e6, 1e-9 * overlap);
}

// Fixed and driven disks anywhere in the storage order (the step skips them in the sums and
// the update): a disk stored before a fixed one rests on it at the overlap m g / kn, a disk
// stored after it falls as semi-implicit Euler says, z_n = z_0 - g dt^2 n (n + 1) / 2, and
// the fixed and driven disks keep their state exactly.
TEST(Fixed, DisksStoredAroundFixedOnesRestOnThemAndFall) {
    const double r = 0.1, dt = 1e-4, g = 9.81, rho = 2000.0;
    WorldDef d = open_space(dt, 0.2, 11.0);
    d.gz = -g;
    World w(d);
    const double m = pi * r * r * rho;
    w.particles.add(0.0, 2.0 * r - m * g / 6.0e6 + 1e-4, r, rho); // 0: rests on 1
    w.particles.add(0.0, 0.0, r, rho);                            // 1: fixed
    w.particles.add(5.0, 50.0, r, rho);                           // 2: falls freely
    w.particles.add(10.0, 0.0, r, rho);                           // 3: driven
    w.particles.add(20.0, 50.0, r, rho);                          // 4: falls freely
    w.particles.fix(1);
    w.particles.drive(3);
    w.initialise();
    const int n = 20000;
    for (int k = 0; k < n; ++k)
        w.step();
    const auto &p = w.particles;
    const double overlap = 2.0 * r - (p.z[0] - p.z[1]);
    EXPECT_NEAR(overlap, m * g / 6.0e6, 1e-9 * overlap);
    const double fall = g * dt * dt * n * (n + 1.0) / 2.0;
    // Each step rounds v and z once: n roundings of numbers below 20 and 50.
    for (const std::size_t i : {std::size_t{2}, std::size_t{4}}) {
        EXPECT_NEAR(p.vz[i], -g * dt * n, n * 20.0 * 1.2e-16);
        EXPECT_NEAR(p.z[i], 50.0 - fall, n * 50.0 * 1.2e-16);
    }
    for (const std::size_t i : {std::size_t{1}, std::size_t{3}}) {
        EXPECT_EQ(p.x[i], i == 1 ? 0.0 : 10.0);
        EXPECT_EQ(p.z[i], 0.0);
        EXPECT_EQ(p.vx[i], 0.0);
        EXPECT_EQ(p.vz[i], 0.0);
        EXPECT_EQ(p.omega[i], 0.0);
        EXPECT_EQ(p.theta[i], 0.0);
    }
}

// Enough disks for the threads (5200), in columns 0.25 m apart: those over the floor land on
// it and stack, those past its end fall on and are lost once below -2 r (a fall of 1.1 to
// 4.1 m: 0.47 to 0.91 s). The walls' disks and the lost ones are found by each thread for
// its own disks: the same world for one thread, two or three.
TEST(Floor, DisksPastTheEndOfTheFloorAreLostWhateverTheThreads) {
    const double r = 0.05, dt = 1e-3;
    const auto run = [&](int threads) {
        set_thread_count(threads);
        World w(on_floor(dt, 0.2, 11.0)); // the floor ends at x = 110 m
        for (int row = 0; row < 13; ++row)
            for (int col = 0; col < 400; ++col)
                w.particles.add(60.125 + 0.25 * col, 1.0 + 0.25 * row, r, 2000.0);
        w.initialise();
        for (int k = 0; k < 1024; ++k)
            w.step();
        set_thread_count(0);
        return w;
    };
    const World one = run(1);
    EXPECT_EQ(one.lost_count(), 200U * 13U);
    for (const int threads : {2, 3}) {
        const World w = run(threads);
        EXPECT_EQ(w.lost_count(), one.lost_count());
        const auto &p = w.particles;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const bool past = p.x0[i] > 110.0;
            EXPECT_EQ(p.active[i] == 0, past) << i;
            EXPECT_EQ(p.fixed[i] != 0, past) << i;
            if (!past) {
                EXPECT_GT(p.z[i], 0.9 * r) << i; // held by the floor
            }
            EXPECT_EQ(p.x[i], one.particles.x[i]) << i;
            EXPECT_EQ(p.z[i], one.particles.z[i]) << i;
        }
    }
}

// Settles a disk on the floor, then launches it horizontally at v0.
World launched_on_floor(double dt, double friction_deg, double v0, double omega0, bool lock) {
    const double r = 0.1;
    World w(on_floor(dt, 0.2, friction_deg));
    const double m = pi * r * r * 2000.0;
    w.particles.add(1.0, r - m * 9.81 / 6.0e6, r, 2000.0);
    if (lock)
        w.particles.lock_rotation(0);
    w.initialise();
    for (int k = 0; k < 2000; ++k)
        w.step();
    w.particles.vx[0] = v0;
    w.particles.omega[0] = omega0;
    return w;
}

TEST(Floor, SlidingDiskDeceleratesAtMuG) {
    const double dt = 1e-4, v0 = 2.0;
    World w = launched_on_floor(dt, 11.0, v0, 0.0, true);
    const double mu = std::tan(11.0 * pi / 180.0);
    const int n = 5000; // 0.5 s, well before it stops at v0 / (mu g) = 1.05 s
    for (int k = 0; k < n; ++k)
        w.step();
    const double decel = (v0 - w.particles.vx[0]) / (n * dt);
    // The normal force equals m g to the static precision of the settled disk.
    EXPECT_NEAR(decel, mu * 9.81, 1e-6 * mu * 9.81);
}

TEST(Floor, SpinningDiskEndsRollingWithAngularMomentumAboutContact) {
    const double dt = 1e-4, r = 0.1, omega0 = 30.0;
    World w = launched_on_floor(dt, 11.0, 0.0, omega0, false);
    for (int k = 0; k < 20000; ++k)
        w.step();
    // L about the contact point: I omega0 = (I + m r^2) omega  =>  omega = omega0 / 3, and a
    // counter-clockwise spin rolls the disk towards -x.
    EXPECT_NEAR(w.particles.omega[0], omega0 / 3.0, 1e-3 * omega0);
    EXPECT_NEAR(w.particles.vx[0], -r * omega0 / 3.0, 1e-3 * r * omega0);
    // Rolling without slipping at the end.
    EXPECT_NEAR(w.particles.vx[0] + r * w.particles.omega[0], 0.0, 1e-3 * r * omega0);
}

TEST(Floor, SlidingFreeDiskEndsRollingAtTwoThirdsOfItsSpeed) {
    const double dt = 1e-4, v0 = 3.0;
    World w = launched_on_floor(dt, 11.0, v0, 0.0, false);
    for (int k = 0; k < 20000; ++k)
        w.step();
    EXPECT_NEAR(w.particles.vx[0], 2.0 * v0 / 3.0, 1e-3 * v0);
}

// A tilted gravity makes the floor an incline of angle `deg`: returns the acceleration
// along the slope, measured over 0.3 s after the disk has settled onto it.
double incline_acceleration(double deg, bool lock) {
    const double dt = 1e-4, r = 0.1, a = deg * pi / 180.0;
    WorldDef d = on_floor(dt, 0.2, 11.0);
    World w(d);
    const double m = pi * r * r * 2000.0;
    w.particles.add(50.0, r - m * 9.81 / 6.0e6, r, 2000.0);
    if (lock)
        w.particles.lock_rotation(0);
    w.initialise();
    for (int k = 0; k < 2000; ++k)
        w.step();
    WorldDef tilted = d;
    tilted.gx = 9.81 * std::sin(a);
    tilted.gz = -9.81 * std::cos(a);
    World w2(tilted);
    w2.particles = w.particles;
    w2.initialise();
    for (int k = 0; k < 2000; ++k) // transient of the tangential spring
        w2.step();
    const double v1 = w2.particles.vx[0];
    for (int k = 0; k < 3000; ++k)
        w2.step();
    return (w2.particles.vx[0] - v1) / (3000 * dt);
}

TEST(Incline, NonRotatingDiskSlidesWhenSteeperThanPhi) {
    const double mu = std::tan(11.0 * pi / 180.0);
    const double a = 15.0 * pi / 180.0;
    const double expected = 9.81 * (std::sin(a) - mu * std::cos(a));
    EXPECT_NEAR(incline_acceleration(15.0, true), expected, 1e-3 * expected);
}

TEST(Incline, NonRotatingDiskSticksWhenFlatterThanPhi) {
    // Stuck: the spring holds it; only the decaying elastic transient moves it.
    EXPECT_NEAR(incline_acceleration(8.0, true), 0.0, 1e-3);
}

TEST(Incline, FreeDiskRollsAtTwoThirdsGSinWhenTanBelowThreeMu) {
    // A disk (I = m r^2 / 2) rolls without slipping while tan(theta) <= 3 mu = 0.583.
    const double a = 20.0 * pi / 180.0;
    const double expected = 2.0 / 3.0 * 9.81 * std::sin(a);
    EXPECT_NEAR(incline_acceleration(20.0, false), expected, 1e-3 * expected);
}

TEST(Incline, FreeDiskSlipsWithMuGCosWhenTanAboveThreeMu) {
    const double mu = std::tan(11.0 * pi / 180.0);
    const double a = 40.0 * pi / 180.0;
    const double expected = 9.81 * (std::sin(a) - mu * std::cos(a));
    EXPECT_NEAR(incline_acceleration(40.0, false), expected, 1e-3 * expected);
}

// Total energy of a frictionless, undamped box of disks: kinetic + gravity + springs.
double energy(const World &w) {
    const auto &p = w.particles;
    double e = w.kinetic_energy();
    for (std::size_t i = 0; i < p.size(); ++i) {
        e += p.m[i] * 9.81 * p.z[i];
        const double d_floor = p.r[i] - p.z[i];
        if (d_floor > 0.0)
            e += 0.5 * 6.0e6 * d_floor * d_floor;
        const double d_left = p.r[i] - p.x[i];
        if (d_left > 0.0)
            e += 0.5 * 6.0e6 * d_left * d_left;
        const double d_right = p.r[i] - (1.0 - p.x[i]);
        if (d_right > 0.0)
            e += 0.5 * 6.0e6 * d_right * d_right;
    }
    for (const auto &pc : w.neighbours().pairs()) {
        const double dx = p.x[pc.j] - p.x[pc.i], dz = p.z[pc.j] - p.z[pc.i];
        const double delta = p.r[pc.i] + p.r[pc.j] - std::sqrt(dx * dx + dz * dz);
        if (delta > 0.0)
            e += 0.5 * 6.0e6 * delta * delta;
    }
    return e;
}

double energy_drift(double dt) {
    WorldDef d = on_floor(dt, 1.0, 0.0);
    d.box.left = d.box.right = true;
    d.box.width = 1.0;
    d.box.floor_length = 0.0;
    World w(d);
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col)
            w.particles.add(0.12 + 0.25 * col + 0.03 * row, 0.15 + 0.25 * row,
                            0.08 + 0.01 * ((row + col) % 3), 2000.0, 0.5 * (col - 1.5), 0.0);
    w.initialise();
    const double e0 = energy(w);
    double worst = 0.0;
    const int n = static_cast<int>(0.5 / dt);
    for (int k = 0; k < n; ++k) {
        w.step();
        worst = std::max(worst, std::abs(energy(w) - e0) / e0);
    }
    return worst;
}

TEST(Energy, UndampedFrictionlessBoxConservesEnergyToABoundShrinkingWithDt) {
    const double coarse = energy_drift(1e-4);
    const double fine = energy_drift(5e-5);
    // Symplectic Euler keeps energy within a bound of order omega dt, without secular drift.
    EXPECT_LT(coarse, 0.05);
    EXPECT_LT(fine, 0.65 * coarse);
}

TEST(Stability, DampedOscillatorLimitSeparatesBoundedFromDivergent) {
    const double r = 0.05, m = pi * r * r * 2000.0;
    const ContactLaw law = ContactLaw::make(6.0e6, 1.5e6, 11.0, 0.2);
    const double w2 = 6.0e6 / m;
    const double gamma = law.cn(m) / (2.0 * m);
    const double limit = stable_dt_damped_oscillator(w2, gamma);
    // Semi-implicit Euler on x'' = -w2 x - 2 gamma x', written out: grows above the limit.
    auto amplitude = [&](double dt) {
        double x = 1.0, v = 0.0;
        for (int k = 0; k < 2000; ++k) {
            v += dt * (-w2 * x - 2.0 * gamma * v);
            x += dt * v;
        }
        return std::abs(x) + std::abs(v) * dt;
    };
    EXPECT_LT(amplitude(0.99 * limit), 1.0);
    EXPECT_GT(amplitude(1.01 * limit), 1.0);
    // A disk resting on the floor, nudged: the full engine agrees with the formula.
    auto nudged_rest = [&](double dt) {
        World w(on_floor(dt, 0.2, 11.0));
        const double z_eq = r - m * 9.81 / 6.0e6;
        w.particles.add(5.0, z_eq - 1e-7, r, 2000.0);
        w.initialise();
        for (int k = 0; k < 4000; ++k)
            w.step();
        return std::abs(w.particles.z[0] - z_eq);
    };
    EXPECT_LT(nudged_rest(0.99 * limit), 1e-9);
    EXPECT_GT(nudged_rest(1.01 * limit), 1e-7);
}

} // namespace
} // namespace mdem
