#include "io/checkpoint.hpp"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

namespace mdem {

namespace {

static_assert(std::endian::native == std::endian::little,
              "checkpoints are written in little-endian order");

constexpr char magic[8] = {'M', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};

std::uint64_t fnv1a(std::string_view s) {
    std::uint64_t h = 1469598103934665603ULL;
    for (const char c : s) {
        h ^= static_cast<unsigned char>(c);
        h *= 1099511628211ULL;
    }
    return h;
}

void put_particles(ByteWriter &w, const ParticleStore &p) {
    for (const auto *v : {&p.x, &p.z, &p.vx, &p.vz, &p.theta, &p.omega, &p.fx, &p.fz, &p.torque,
                          &p.r, &p.m, &p.inv_m, &p.inv_i, &p.x0, &p.z0})
        w.put_vector(*v);
    w.put_vector(p.id);
    w.put_vector(p.fixed);
    w.put_vector(p.active);
    w.put_vector(p.driven);
}

ParticleStore get_particles(ByteReader &r) {
    ParticleStore p;
    for (auto *v : {&p.x, &p.z, &p.vx, &p.vz, &p.theta, &p.omega, &p.fx, &p.fz, &p.torque, &p.r,
                    &p.m, &p.inv_m, &p.inv_i, &p.x0, &p.z0})
        *v = r.get_vector<double>();
    p.id = r.get_vector<std::int64_t>();
    p.fixed = r.get_vector<std::uint8_t>();
    p.active = r.get_vector<std::uint8_t>();
    p.driven = r.get_vector<std::uint8_t>();
    const std::size_t n = p.x.size();
    for (const auto *v : {&p.z, &p.vx, &p.vz, &p.theta, &p.omega, &p.fx, &p.fz, &p.torque, &p.r,
                          &p.m, &p.inv_m, &p.inv_i, &p.x0, &p.z0})
        if (v->size() != n)
            r.fail("particle arrays of different lengths");
    if (p.id.size() != n || p.fixed.size() != n || p.active.size() != n || p.driven.size() != n)
        r.fail("particle arrays of different lengths");
    return p;
}

} // namespace

void save_checkpoint(const std::filesystem::path &path, const WorldState &s,
                     const std::string &extra, const std::string &version) {
    ByteWriter w;
    w.put_string(version);
    put_particles(w, s.particles);
    w.put_vector(s.pairs);
    w.put_vector(s.x_ref);
    w.put_vector(s.z_ref);
    for (const auto &h : s.wall_s)
        w.put_vector(h);
    for (const bool on : s.wall_on)
        w.put<std::uint8_t>(on ? 1 : 0);
    w.put(s.time);
    w.put(s.steps);
    w.put<std::uint64_t>(s.lost);
    w.put<std::uint8_t>(s.bonds_formed ? 1 : 0);
    w.put_vector(s.bonds);
    w.put_vector(s.bond_theta_ref);
    w.put<std::uint64_t>(s.bonds_formed_count);
    w.put<std::uint64_t>(s.tension_breaks);
    w.put<std::uint64_t>(s.shear_breaks);
    w.put<std::uint8_t>(s.bonds_breakable ? 1 : 0);
    w.put_string(extra);
    const std::string &payload = w.bytes();

    ByteWriter file;
    std::string out(magic, sizeof magic);
    file.put<std::uint32_t>(checkpoint_format);
    file.put<std::uint64_t>(payload.size());
    out += file.bytes();
    out += payload;
    ByteWriter tail;
    tail.put<std::uint64_t>(fnv1a(payload));
    out += tail.bytes();
    write_file_atomic(path, out);
}

Checkpoint load_checkpoint(const std::filesystem::path &path, const std::string &version) {
    const std::string name = path.string();
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw CheckpointError(name + ": cannot read the checkpoint");
    std::ostringstream buf;
    buf << in.rdbuf();
    const std::string data = buf.str();
    const std::size_t head = sizeof magic + 4 + 8;
    if (data.size() < head + 8 || std::memcmp(data.data(), magic, sizeof magic) != 0)
        throw CheckpointError(name + ": not an mdem checkpoint (no MDEMCKPT header)");
    ByteReader hr(std::string_view(data).substr(sizeof magic, 12), name);
    const auto format = hr.get<std::uint32_t>();
    const auto size = hr.get<std::uint64_t>();
    if (format != checkpoint_format)
        throw CheckpointError(name + ": checkpoint format " + std::to_string(format) +
                              ", this mdem reads format " + std::to_string(checkpoint_format));
    if (size != data.size() - head - 8)
        throw CheckpointError(name + ": corrupted checkpoint: its length does not match "
                                     "(truncated?)");
    const std::string_view payload = std::string_view(data).substr(head, size);
    ByteReader tr(std::string_view(data).substr(head + size, 8), name);
    if (tr.get<std::uint64_t>() != fnv1a(payload))
        throw CheckpointError(name + ": corrupted checkpoint: checksum mismatch");

    ByteReader r(payload, name);
    Checkpoint c;
    c.version = r.get_string();
    if (c.version != version)
        throw CheckpointError(name + ": written by mdem " + c.version + ", this is mdem " +
                              version + "; resume it with the version that wrote it");
    WorldState &s = c.world;
    s.particles = get_particles(r);
    s.pairs = r.get_vector<PairContact>();
    s.x_ref = r.get_vector<double>();
    s.z_ref = r.get_vector<double>();
    for (auto &h : s.wall_s)
        h = r.get_vector<double>();
    for (auto &on : s.wall_on)
        on = r.get<std::uint8_t>() != 0;
    s.time = r.get<double>();
    s.steps = r.get<std::uint64_t>();
    s.lost = static_cast<std::size_t>(r.get<std::uint64_t>());
    s.bonds_formed = r.get<std::uint8_t>() != 0;
    s.bonds = r.get_vector<Bond>();
    s.bond_theta_ref = r.get_vector<double>();
    s.bonds_formed_count = static_cast<std::size_t>(r.get<std::uint64_t>());
    s.tension_breaks = static_cast<std::size_t>(r.get<std::uint64_t>());
    s.shear_breaks = static_cast<std::size_t>(r.get<std::uint64_t>());
    s.bonds_breakable = r.get<std::uint8_t>() != 0;
    c.extra = r.get_string();
    if (!r.at_end())
        r.fail("data after the end");
    const std::size_t n = s.particles.size();
    for (const auto &pc : s.pairs)
        if (pc.i >= n || pc.j >= n)
            r.fail("a contact names a disk that does not exist");
    for (const auto &b : s.bonds)
        if (b.i >= n || b.j >= n)
            r.fail("a bond names a disk that does not exist");
    if (!s.bond_theta_ref.empty() && s.bond_theta_ref.size() != n)
        r.fail("bond reference rotations of the wrong length");
    if (s.x_ref.size() != n || s.z_ref.size() != n)
        r.fail("neighbour references of the wrong length");
    for (const auto &h : s.wall_s)
        if (h.size() != n)
            r.fail("wall histories of the wrong length");
    return c;
}

} // namespace mdem
