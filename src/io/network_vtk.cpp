#include "io/network_vtk.hpp"

#include <array>
#include <cmath>
#include <cstdint>

namespace mdem {

std::string bonds_to_vtp(const ParticleStore &p, const BondNetwork &bonds, double time) {
    std::vector<std::int64_t> point_of(p.size(), -1);
    std::vector<double> xyz;
    std::vector<std::int64_t> ids;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (!p.active[i])
            continue;
        point_of[i] = static_cast<std::int64_t>(ids.size());
        xyz.insert(xyz.end(), {p.x[i], 0.0, p.z[i]});
        ids.push_back(p.id[i]);
    }
    std::vector<std::int64_t> lines;
    std::vector<double> strain, normal, shear;
    const BondLaw &law = bonds.law();
    for (const Bond &b : bonds.bonds()) {
        if (point_of[b.i] < 0 || point_of[b.j] < 0)
            continue;
        const BondLaw::Result f =
            law.evaluate(p.x[b.j] - p.x[b.i], p.z[b.j] - p.z[b.i], b.dx, b.dz, b.dlen);
        lines.push_back(point_of[b.i]);
        lines.push_back(point_of[b.j]);
        strain.push_back(f.en / (law.kcn * b.dlen));
        normal.push_back(f.en);
        shear.push_back(std::sqrt(f.es2));
    }
    VtpBuilder v;
    v.set_points(std::move(xyz));
    v.set_lines(std::move(lines));
    v.add_point_array("id", 1, ids);
    v.add_cell_array("strain", 1, strain);
    v.add_cell_array("normal_force", 1, normal);
    v.add_cell_array("shear_force", 1, shear);
    const std::array<double, 1> t = {time};
    v.add_field_array("TimeValue", t);
    return v.str();
}

std::string cracks_to_vtp(const std::vector<CrackEvent> &cracks, double time) {
    std::vector<double> xyz, when, normal, strain;
    std::vector<std::uint8_t> mode;
    std::vector<std::int64_t> id_i, id_j;
    for (const CrackEvent &c : cracks) {
        xyz.insert(xyz.end(), {c.x, 0.0, c.z});
        when.push_back(c.time);
        normal.insert(normal.end(), {c.nx, 0.0, c.nz});
        strain.push_back(c.strain);
        mode.push_back(static_cast<std::uint8_t>(c.mode));
        id_i.push_back(c.id_i);
        id_j.push_back(c.id_j);
    }
    VtpBuilder v;
    v.set_points(std::move(xyz));
    v.set_verts_all_points();
    v.add_point_array("mode", 1, mode);
    v.add_point_array("time", 1, when);
    v.add_point_array("bond_direction", 3, normal);
    v.add_point_array("strain", 1, strain);
    v.add_point_array("id_i", 1, id_i);
    v.add_point_array("id_j", 1, id_j);
    const std::array<double, 1> t = {time};
    v.add_field_array("TimeValue", t);
    return v.str();
}

} // namespace mdem
