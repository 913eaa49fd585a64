// BaseMotion is the prescribed horizontal motion of the base in an earthquake: an
// acceleration A sin(2 pi f tau) (tau = t - start), brought in and out without a velocity
// jump and without drift. It is defined through the base displacement
//     u(tau) = -(A / w^2) e(tau) sin(w tau),   w = 2 pi f,
// with e a cosine taper rising from 0 to 1 over `ramp_cycles` cycles (and falling back at the
// end of a finite duration). Where e = 1 the acceleration u'' is exactly A sin(w tau); u and
// u' are zero at the start and at the end, so the base neither jumps nor drifts. Pure
// functions of time, no state.
#pragma once

namespace mdem {

struct BaseMotion {
    double amplitude = 0.0;   // A, m/s^2
    double frequency = 2.0;   // f, Hz
    double start = 0.0;       // s
    double duration = 0.0;    // s; <= 0: until the end of the run (no closing taper)
    double ramp_cycles = 1.0; // cycles of the taper at each end

    bool active() const { return amplitude != 0.0; }
    double displacement(double t) const; // u, m
    double velocity(double t) const;     // u', m/s
    double acceleration(double t) const; // u'', m/s^2

private:
    struct Envelope {
        double e, de, dde; // e and its first two derivatives
    };
    Envelope envelope(double tau) const;
};

} // namespace mdem
