#include "analysis/deposit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mdem {

namespace {
bool counts(const ParticleStore &p, std::size_t i) {
    return !p.fixed[i] && p.active[i];
}
} // namespace

double runout(const ParticleStore &p, double floor_level) {
    double best = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (!counts(p, i))
            continue;
        if (p.z[i] - p.r[i] - floor_level < 0.5 * p.r[i])
            best = std::max(best, p.x[i] + p.r[i]);
    }
    return best;
}

SurfaceFit deposit_angle(const ParticleStore &p, double floor_level) {
    SurfaceFit fit;
    double rsum = 0.0, xmax = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (!counts(p, i))
            continue;
        rsum += p.r[i];
        xmax = std::max(xmax, p.x[i] + p.r[i]);
        ++n;
    }
    if (n == 0)
        return fit;
    const double w = 2.0 * rsum / static_cast<double>(n);
    const auto cols = static_cast<std::size_t>(std::ceil(std::max(xmax, w) / w));
    std::vector<double> h(cols, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (!counts(p, i) || p.x[i] < 0.0)
            continue;
        const auto c = std::min(cols - 1, static_cast<std::size_t>(p.x[i] / w));
        h[c] = std::max(h[c], p.z[i] + p.r[i] - floor_level);
    }
    fit.column_h = h;
    fit.column_x.resize(cols);
    for (std::size_t c = 0; c < cols; ++c)
        fit.column_x[c] = (static_cast<double>(c) + 0.5) * w;
    const auto top = static_cast<std::size_t>(std::max_element(h.begin(), h.end()) - h.begin());
    const double hmax = h[top];
    fit.height_max = hmax;
    double sx = 0, sz = 0, sxx = 0, sxz = 0;
    bool started = false;
    for (std::size_t c = top; c < cols; ++c) {
        if (h[c] < 0.1 * hmax)
            break; // the toe
        if (h[c] > 0.9 * hmax)
            continue;
        const double x = fit.column_x[c];
        if (!started)
            fit.x_from = x;
        started = true;
        fit.x_to = x;
        sx += x;
        sz += h[c];
        sxx += x * x;
        sxz += x * h[c];
        ++fit.points;
    }
    if (fit.points < 2)
        return fit;
    const double m = static_cast<double>(fit.points);
    const double slope = (m * sxz - sx * sz) / (m * sxx - sx * sx);
    fit.angle_deg = -std::atan(slope) * 180.0 / std::numbers::pi;
    return fit;
}

double displaced_fraction(const ParticleStore &p, double threshold) {
    std::size_t n = 0, moved = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.fixed[i] && p.active[i])
            continue; // a floor grain (a lost disk is fixed too, but inactive)
        ++n;
        const double dx = p.x[i] - p.x0[i], dz = p.z[i] - p.z0[i];
        // A lost disk (fallen off the floor) has moved by definition.
        moved += (!p.active[i] || dx * dx + dz * dz > threshold * threshold) ? 1U : 0U;
    }
    return n ? static_cast<double>(moved) / static_cast<double>(n) : 0.0;
}

} // namespace mdem
