// Assembly is a list of disks as a packing is stored and exchanged: centre, radius and
// optional velocities, in the columns of the assembly CSV format (x, z, r, vx, vz, omega).
#pragma once

#include <cstddef>
#include <vector>

namespace mdem {

struct Assembly {
    std::vector<double> x, z, r;       // m
    std::vector<double> vx, vz, omega; // m/s, rad/s; same length as x

    std::size_t size() const { return x.size(); }
    void add(double px, double pz, double radius, double pvx = 0.0, double pvz = 0.0,
             double pomega = 0.0) {
        x.push_back(px);
        z.push_back(pz);
        r.push_back(radius);
        vx.push_back(pvx);
        vz.push_back(pvz);
        omega.push_back(pomega);
    }
};

} // namespace mdem
