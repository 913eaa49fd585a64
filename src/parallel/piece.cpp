// Piece (parallel/piece.hpp): the deal of the disks among the ranks, the ghosts' updates and
// the gathers of the whole state.
#include "parallel/piece.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>

namespace mdem {

namespace {

constexpr std::size_t npos = ~std::size_t{0};
constexpr std::uint32_t no_place = ~std::uint32_t{0};

// One disk as it travels between ranks: every per-disk field of a WorldState.
struct DiskRecord {
    std::uint64_t global;
    std::int64_t id;
    double x, z, vx, vz, theta, omega, fx, fz, torque, r, m, inv_m, inv_i, x0, z0, x_ref, z_ref;
    std::array<double, wall_count> wall_s, wall_m;
    double theta_ref;
    std::uint8_t fixed, active, driven, material;
};
struct PairRecord {
    std::uint64_t gi, gj;
    double s, rolling;
};
struct BondRecord {
    std::uint64_t gi, gj;
    double dx, dz, dlen;
};
struct EventRecord {
    std::uint64_t step, gi, gj;
    CrackEvent event;
};
// The state the ghosts' updates carry, and a probe's gather.
constexpr std::size_t ghost_fields = 6; // x, z, vx, vz, theta, omega
struct ProbeRecord {
    std::uint64_t global;
    double x, z, vx, vz, theta, omega, fx, fz, torque, inv_m;
    std::uint8_t active, fixed;
};

template <class T> void put(Bytes &b, const T &v) {
    const std::size_t n = b.size();
    b.resize(n + sizeof v);
    std::memcpy(b.data() + n, &v, sizeof v);
}
template <class T> void put_all(Bytes &b, const std::vector<T> &v) {
    put<std::uint64_t>(b, v.size());
    const std::size_t n = b.size();
    b.resize(n + v.size() * sizeof(T));
    if (!v.empty())
        std::memcpy(b.data() + n, v.data(), v.size() * sizeof(T));
}

// Reads what put and put_all wrote, in order; a message shorter than it says is a fault of
// the program, not of input.
class Reader {
public:
    explicit Reader(const Bytes &b) : b_(b) {}
    template <class T> T get() {
        T v;
        take(&v, sizeof v);
        return v;
    }
    // An empty message holds empty lists (nothing was sent).
    template <class T> void get_all(std::vector<T> &into) {
        if (b_.empty())
            return;
        const auto n = static_cast<std::size_t>(get<std::uint64_t>());
        const std::size_t at = into.size();
        into.resize(at + n);
        take(into.data() + at, n * sizeof(T));
    }

private:
    void take(void *to, std::size_t n) {
        if (n > b_.size() - at_)
            throw std::logic_error("parallel: a message shorter than its contents");
        if (n != 0)
            std::memcpy(to, b_.data() + at_, n);
        at_ += n;
    }
    const Bytes &b_;
    std::size_t at_ = 0;
};

template <class R> bool by_pair(const R &a, const R &b) {
    return a.gi < b.gi || (a.gi == b.gi && a.gj < b.gj);
}

// How far beyond its slab a piece holds the others' disks: any pair the neighbour list can
// hold (r_i + r_j + skin, with a skin's worth of motion since the list was found) and any
// bond that can form (eq. 1, dcr1 (r_i + r_j), the disks then within half a skin of where
// they were when the disks were last dealt). Bonds formed are followed by their partners.
double ghost_reach(const World &w) {
    const auto &p = w.particles;
    double rmax = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
        rmax = std::max(rmax, p.r[i]);
    double dcr1 = w.def().bond_law.dcr1;
    for (const BondLaw &b : w.def().materials.bond)
        dcr1 = std::max(dcr1, b.dcr1);
    return std::max(1.0, dcr1) * 2.0 * rmax + 2.0 * w.def().skin;
}

// What the records carry besides the disks' own arrays: rolling histories, reference
// rotations.
struct Extras {
    bool rolling, walls_rolling, theta_ref;
    static Extras of(const WorldStateView &s) {
        return {!s.pair_rolling.empty(), !s.wall_rolling[0].empty(),
                s.bonds_formed && s.bond_theta_ref.size() == s.particles.size()};
    }
};

// Disk k of a state as a record, under its storage index in the whole world.
DiskRecord record_of(const WorldStateView &s, std::size_t k, std::uint64_t global, Extras e) {
    const auto &p = s.particles;
    DiskRecord d{};
    d.global = global;
    d.id = p.id[k];
    d.x = p.x[k], d.z = p.z[k], d.vx = p.vx[k], d.vz = p.vz[k];
    d.theta = p.theta[k], d.omega = p.omega[k];
    d.fx = p.fx[k], d.fz = p.fz[k], d.torque = p.torque[k];
    d.r = p.r[k], d.m = p.m[k], d.inv_m = p.inv_m[k], d.inv_i = p.inv_i[k];
    d.x0 = p.x0[k], d.z0 = p.z0[k];
    d.x_ref = k < s.x_ref.size() ? s.x_ref[k] : p.x[k];
    d.z_ref = k < s.z_ref.size() ? s.z_ref[k] : p.z[k];
    for (std::size_t w = 0; w < wall_count; ++w) {
        d.wall_s[w] = k < s.wall_s[w].size() ? s.wall_s[w][k] : 0.0;
        d.wall_m[w] = e.walls_rolling ? s.wall_rolling[w][k] : 0.0;
    }
    d.theta_ref = e.theta_ref ? s.bond_theta_ref[k] : 0.0;
    d.fixed = p.fixed[k], d.active = p.active[k], d.driven = p.driven[k];
    d.material = p.material[k];
    return d;
}

// A state's per-disk arrays sized for m disks (their memory kept), and its pairs and bonds
// emptied.
void size_state(WorldState &st, std::size_t m, Extras e) {
    ParticleStore &q = st.particles;
    for (auto *a : {&q.x, &q.z, &q.vx, &q.vz, &q.theta, &q.omega, &q.fx, &q.fz, &q.torque, &q.r,
                    &q.m, &q.inv_m, &q.inv_i, &q.x0, &q.z0})
        a->resize(m);
    q.id.resize(m);
    for (auto *a : {&q.fixed, &q.active, &q.driven, &q.material})
        a->resize(m);
    st.x_ref.resize(m);
    st.z_ref.resize(m);
    for (std::size_t w = 0; w < wall_count; ++w) {
        st.wall_s[w].resize(m);
        st.wall_rolling[w].resize(e.walls_rolling ? m : 0);
    }
    st.bond_theta_ref.resize(e.theta_ref ? m : 0);
    st.pairs.clear();
    st.pair_rolling.clear();
    st.bonds.clear();
    st.lost = 0;
}

// A record into disk k of a state sized by size_state.
void place(WorldState &st, std::size_t k, const DiskRecord &d, Extras e) {
    ParticleStore &q = st.particles;
    q.id[k] = d.id;
    q.x[k] = d.x, q.z[k] = d.z, q.vx[k] = d.vx, q.vz[k] = d.vz;
    q.theta[k] = d.theta, q.omega[k] = d.omega;
    q.fx[k] = d.fx, q.fz[k] = d.fz, q.torque[k] = d.torque;
    q.r[k] = d.r, q.m[k] = d.m, q.inv_m[k] = d.inv_m, q.inv_i[k] = d.inv_i;
    q.x0[k] = d.x0, q.z0[k] = d.z0;
    q.fixed[k] = d.fixed, q.active[k] = d.active, q.driven[k] = d.driven;
    q.material[k] = d.material;
    st.x_ref[k] = d.x_ref;
    st.z_ref[k] = d.z_ref;
    for (std::size_t w = 0; w < wall_count; ++w) {
        st.wall_s[w][k] = d.wall_s[w];
        if (e.walls_rolling)
            st.wall_rolling[w][k] = d.wall_m[w];
    }
    if (e.theta_ref)
        st.bond_theta_ref[k] = d.theta_ref;
    st.lost += d.active ? 0U : 1U;
}

// The pairs (or bonds) a deal keeps, in storage order: this rank's own, `count` of them in
// its world's order (`mine(k, i, j)`: whether item k is kept, and its new places i < j),
// merged with the others' records, sorted (`place(rec, i, j)`: whether both its disks are
// held, and where); `take_mine(k, i, j)` and `take(rec, i, j)` add each in turn.
template <class Rec, class Mine, class Place, class TakeMine, class Take>
void merge_kept(std::size_t count, Mine &&mine, const std::vector<Rec> &others, Place &&place,
                TakeMine &&take_mine, Take &&take) {
    std::size_t o = 0;
    std::uint32_t oi = 0, oj = 0;
    const auto next = [&] {
        while (o < others.size() && !place(others[o], oi, oj))
            ++o;
    };
    const auto take_other = [&] {
        take(others[o++], oi, oj);
        next();
    };
    next();
    for (std::size_t k = 0; k < count; ++k) {
        std::uint32_t i = 0, j = 0;
        if (!mine(k, i, j))
            continue;
        while (o < others.size() && (oi < i || (oi == i && oj < j)))
            take_other();
        take_mine(k, i, j);
    }
    while (o < others.size())
        take_other();
}

} // namespace

// A world's state to deal the disks from, with each disk's storage index in the whole world
// and whether the dealing rank owns it (sends it and its pairs and bonds).
struct Piece::Source {
    WorldStateView state;
    std::span<const std::uint64_t> global;
    std::span<const std::uint8_t> own;
};

// What a deal builds, kept from one deal to the next with the memory it took.
struct Piece::Buffers {
    std::vector<std::vector<DiskRecord>> disks; // to each rank
    std::vector<std::vector<PairRecord>> pairs;
    std::vector<std::vector<BondRecord>> bonds;
    std::vector<DiskRecord> got_disks; // from every rank
    std::vector<PairRecord> got_pairs;
    std::vector<BondRecord> got_bonds;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order;
    std::vector<std::pair<std::uint32_t, int>> extra;
    std::vector<std::uint32_t> renumber; // each disk's place after the deal, if kept
    std::vector<std::uint64_t> global;   // the piece's storage indices and owners after it
    std::vector<std::uint8_t> own;
    WorldState spare;       // the piece's state before the last deal
    Bytes mine;             // a gather's message
    std::vector<Bytes> all; // on rank 0, every rank's
};

Piece::Piece(const World &whole, Transport &transport)
    : t_(transport), local_(whole.def()), buf_(std::make_unique<Buffers>()) {
    const auto &p = whole.particles;
    whole_n_ = p.size();
    reach_ = ghost_reach(whole);
    bonds_formed_ = whole.bonds().formed();
    formed_ = whole.bonds().formed_count();
    const auto &b = whole.bonds().break_counts();
    breaks_ = {b[0], b[1], b[2]};
    local_.hold_schedule = whole.hold_schedule;
    local_.profiling = whole.profiling;
    // Every rank deals from the whole world, all of it its own, to itself alone.
    std::vector<std::uint64_t> global(whole_n_);
    std::iota(global.begin(), global.end(), std::uint64_t{0});
    const std::vector<std::uint8_t> all(whole_n_, 1);
    deal(Source{whole.state(), global, all}, false);
    local_.take_clock(whole);
    local_.attach(this);
    warm_buffers();
}

Piece::~Piece() {
    local_.attach(nullptr);
}

// The deals' buffers given the memory a deal of this piece will take (touched: faulted in
// now, while the run is set up, rather than in its first deal), with room for a tenth more.
void Piece::warm_buffers() {
    Buffers &bf = *buf_;
    const WorldStateView s = local_.state();
    const std::size_t m = s.particles.size() + s.particles.size() / 10;
    const std::size_t pairs = s.pairs.size() + s.pairs.size() / 10;
    const std::size_t bonds = s.bonds.size() + s.bonds.size() / 10;
    size_state(bf.spare, m, Extras::of(s));
    bf.spare.pairs.resize(pairs);
    bf.spare.bonds.resize(bonds);
    if (!s.pair_rolling.empty())
        bf.spare.pair_rolling.resize(pairs);
    const auto touch = [](auto &v, std::size_t n) {
        v.resize(n);
        v.clear();
    };
    bf.disks.resize(static_cast<std::size_t>(t_.size()));
    touch(bf.disks[static_cast<std::size_t>(t_.rank())], m);
    touch(bf.got_disks, m);
    touch(bf.order, m);
    touch(bf.renumber, m);
    touch(bf.global, m);
    touch(bf.own, m);
}

std::size_t Piece::local_of(std::uint64_t global) const {
    const auto it = std::lower_bound(global_.begin(), global_.end(), global);
    return it != global_.end() && *it == global ? static_cast<std::size_t>(it - global_.begin())
                                                : npos;
}

std::uint64_t Piece::global_of_id(std::int64_t id) const {
    const auto it = std::lower_bound(ids_.begin(), ids_.end(), std::pair{id, std::uint32_t{0}});
    if (it == ids_.end() || it->first != id)
        throw std::logic_error("parallel: a crack event names a disk this rank does not hold");
    return global_[it->second];
}

// The disks dealt from `src`: new cuts; each own disk sent to the rank whose slab holds it,
// to every rank within reach of its slab, and to the ranks of its bond partners; each pair
// and bond sent with its first disk (to every rank that gets that disk; a rank keeps those
// whose two disks it holds). Without `exchange` (every rank holding the whole world), each
// rank takes its own piece alone and nothing is sent. Then this rank's world restored from
// what it got, in the whole world's order, and the ghosts' plan made.
void Piece::deal(const Source &src, bool exchange) {
    const WorldStateView &s = src.state;
    const auto &p = s.particles;
    const std::size_t n = p.size();
    const int ranks = t_.size(), me = t_.rank();
    grid_ = balanced_grid(
        p.x, p.z, [&](std::size_t k) { return src.own[k] && p.active[k]; }, ranks,
        requested_grid_shape(), exchange ? &t_ : nullptr);
    // Each own disk's ranks: the pieces within reach, and those of its bond partners.
    const auto is_near = [&](std::size_t k, int rank) {
        bool found = false;
        grid_.near(p.x[k], p.z[k], reach_, [&](int r) { found |= r == rank; });
        return found;
    };
    Buffers &bf = *buf_;
    std::vector<std::pair<std::uint32_t, int>> &extra = bf.extra; // (disk, rank)
    extra.clear();
    for (const Bond &b : s.bonds) {
        const int oi = grid_.owner_of(p.x[b.i], p.z[b.i]), oj = grid_.owner_of(p.x[b.j], p.z[b.j]);
        if (src.own[b.i] && !is_near(b.i, oj))
            extra.emplace_back(b.i, oj);
        if (src.own[b.j] && !is_near(b.j, oi))
            extra.emplace_back(b.j, oi);
    }
    std::sort(extra.begin(), extra.end());
    extra.erase(std::unique(extra.begin(), extra.end()), extra.end());
    // Calls f(rank) for each rank disk k goes to (only this one without `exchange`).
    const auto each_rank = [&](std::size_t k, auto &&f) {
        if (!src.own[k])
            return;
        grid_.near(p.x[k], p.z[k], reach_, [&](int r) {
            if (exchange || r == me)
                f(r);
        });
        auto it = std::lower_bound(extra.begin(), extra.end(),
                                   std::pair{static_cast<std::uint32_t>(k), 0});
        for (; it != extra.end() && it->first == k; ++it)
            if (exchange || it->second == me)
                f(it->second);
    };
    const Extras extras = Extras::of(s);
    const bool rolling = extras.rolling;
    auto &disks = bf.disks;
    auto &pairs = bf.pairs;
    auto &bonds = bf.bonds;
    disks.resize(static_cast<std::size_t>(ranks));
    pairs.resize(static_cast<std::size_t>(ranks));
    bonds.resize(static_cast<std::size_t>(ranks));
    for (std::size_t r = 0; r < disks.size(); ++r) {
        disks[r].clear();
        pairs[r].clear();
        bonds[r].clear();
    }
    for (std::size_t k = 0; k < n; ++k)
        each_rank(k, [&](int r) {
            disks[static_cast<std::size_t>(r)].push_back(record_of(s, k, src.global[k], extras));
        });
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        const PairContact &pc = s.pairs[k];
        const PairRecord rec{src.global[pc.i], src.global[pc.j], pc.s,
                             rolling ? s.pair_rolling[k] : 0.0};
        each_rank(pc.i, [&](int r) {
            if (r != me) // this rank's own pairs are taken from its world below
                pairs[static_cast<std::size_t>(r)].push_back(rec);
        });
    }
    for (const Bond &b : s.bonds) {
        const BondRecord rec{src.global[b.i], src.global[b.j], b.dx, b.dz, b.dlen};
        each_rank(b.i, [&](int r) {
            if (r != me)
                bonds[static_cast<std::size_t>(r)].push_back(rec);
        });
    }
    // The state every rank shares, built in the arrays of the state before the last deal.
    WorldState &st = bf.spare;
    st.wall_on = s.wall_on;
    st.time = s.time;
    st.steps = s.steps;
    st.bonds_formed = s.bonds_formed;
    st.bonds_breakable = s.bonds_breakable;
    // What this rank gets: its own records where they are (kept buffers: fresh memory costs
    // its page faults, on this project's machine as much as the deal's copies), the others'
    // appended from their messages.
    auto &got_disks = bf.got_disks;
    auto &got_pairs = bf.got_pairs;
    auto &got_bonds = bf.got_bonds;
    got_pairs.clear();
    got_bonds.clear();
    const auto self = static_cast<std::size_t>(me);
    got_disks.clear();
    got_disks.swap(disks[self]);
    if (exchange) {
        std::vector<Bytes> to(static_cast<std::size_t>(ranks));
        for (std::size_t r = 0; r < to.size(); ++r) {
            if (r == self || (disks[r].empty() && pairs[r].empty() && bonds[r].empty()))
                continue; // no message
            put_all(to[r], disks[r]);
            put_all(to[r], pairs[r]);
            put_all(to[r], bonds[r]);
            traffic_.deal_bytes += to[r].size();
        }
        ++traffic_.deals;
        const std::vector<Bytes> from = t_.all_to_all(std::move(to));
        for (const Bytes &b : from) {
            Reader in(b);
            in.get_all(got_disks);
            in.get_all(got_pairs);
            in.get_all(got_bonds);
        }
    }
    // Each sender's disks come in storage order: their places in it, sorted (not the records).
    auto &order = bf.order;
    order.resize(got_disks.size());
    for (std::size_t k = 0; k < got_disks.size(); ++k)
        order[k] = {got_disks[k].global, static_cast<std::uint32_t>(k)};
    std::sort(order.begin(), order.end());
    // The local world, in the whole world's order.
    const std::size_t m = got_disks.size();
    size_state(st, m, extras);
    // The new places' storage indices and owners (the source's, which `src` may be, are read
    // below: they are replaced at the end).
    auto &global = bf.global;
    auto &own = bf.own;
    global.resize(m);
    own.resize(m);
    own_n_ = 0;
    for (std::size_t k = 0; k < m; ++k) {
        const DiskRecord &d = got_disks[order[k].second];
        global[k] = d.global;
        place(st, k, d, extras);
        own[k] = grid_.owner_of(d.x, d.z) == me ? 1 : 0;
        own_n_ += own[k];
    }
    // The new place of each disk of the world dealt from that this rank holds after the deal
    // (both lists in storage order: one walk).
    auto &renumber = bf.renumber;
    renumber.assign(n, no_place);
    for (std::size_t k = 0, at = 0; k < n && at < m; ++k) {
        while (at < m && global[at] < src.global[k])
            ++at;
        if (at < m && global[at] == src.global[k])
            renumber[k] = static_cast<std::uint32_t>(at);
    }
    got_disks.clear();
    // The pairs and bonds whose two disks this rank holds, in the whole world's order: its
    // own, from its world (renumbered, in order), merged with the others' (sorted).
    std::sort(got_pairs.begin(), got_pairs.end(), by_pair<PairRecord>);
    std::sort(got_bonds.begin(), got_bonds.end(), by_pair<BondRecord>);
    const auto kept = [&](std::uint32_t i, std::uint32_t j) {
        return src.own[i] && renumber[i] != no_place && renumber[j] != no_place;
    };
    const auto new_place = [&](std::uint64_t g) {
        const auto it = std::lower_bound(global.begin(), global.end(), g);
        return it != global.end() && *it == g ? static_cast<std::size_t>(it - global.begin())
                                              : npos;
    };
    const auto place = [&](const auto &rec, std::uint32_t &i, std::uint32_t &j) {
        const std::size_t a = new_place(rec.gi), b = new_place(rec.gj);
        i = static_cast<std::uint32_t>(a);
        j = static_cast<std::uint32_t>(b);
        return a != npos && b != npos;
    };
    const auto kept_pair = [&](std::size_t k, std::uint32_t &i, std::uint32_t &j) {
        const PairContact &pc = s.pairs[k];
        i = renumber[pc.i];
        j = renumber[pc.j];
        return kept(pc.i, pc.j);
    };
    merge_kept(
        s.pairs.size(), kept_pair, got_pairs, place,
        [&](std::size_t k, std::uint32_t i, std::uint32_t j) {
            st.pairs.push_back({i, j, s.pairs[k].s});
            if (rolling)
                st.pair_rolling.push_back(s.pair_rolling[k]);
        },
        [&](const PairRecord &pr, std::uint32_t i, std::uint32_t j) {
            st.pairs.push_back({i, j, pr.s});
            if (rolling)
                st.pair_rolling.push_back(pr.rolling);
        });
    const auto kept_bond = [&](std::size_t k, std::uint32_t &i, std::uint32_t &j) {
        const Bond &bd = s.bonds[k];
        i = renumber[bd.i];
        j = renumber[bd.j];
        return kept(bd.i, bd.j);
    };
    merge_kept(
        s.bonds.size(), kept_bond, got_bonds, place,
        [&](std::size_t k, std::uint32_t i, std::uint32_t j) {
            const Bond &bd = s.bonds[k];
            st.bonds.push_back({i, j, bd.dx, bd.dz, bd.dlen});
        },
        [&](const BondRecord &br, std::uint32_t i, std::uint32_t j) {
            st.bonds.push_back({i, j, br.dx, br.dz, br.dlen});
        });
    st.bonds_formed_count = st.bonds.size();
    got_pairs.clear();
    got_bonds.clear();
    global_.swap(global);
    own_.swap(own);
    // The ids of the disks held, for the crack events (which name disks by id).
    ids_.resize(m);
    for (std::size_t k = 0; k < m; ++k)
        ids_[k] = {st.particles.id[k], static_cast<std::uint32_t>(k)};
    std::sort(ids_.begin(), ids_.end());
    local_.swap_in(st); // `st` keeps the state before, its memory for the next deal
    if (exchange)
        local_.rebuild_list();
    plan_ghosts();
}

// Each ghost asks its owner (the rank whose slab holds it) for its updates; the owners learn
// who holds their disks.
void Piece::plan_ghosts() {
    const auto ranks = static_cast<std::size_t>(t_.size());
    const auto &p = local_.particles;
    std::vector<std::vector<std::uint64_t>> wanted(ranks);
    recv_.clear();
    std::vector<std::vector<std::uint32_t>> from(ranks);
    for (std::size_t k = 0; k < p.size(); ++k)
        if (!own_[k]) {
            const auto r = static_cast<std::size_t>(grid_.owner_of(p.x[k], p.z[k]));
            wanted[r].push_back(global_[k]);
            from[r].push_back(static_cast<std::uint32_t>(k));
        }
    std::vector<Bytes> to(ranks);
    for (std::size_t r = 0; r < ranks; ++r) {
        if (!wanted[r].empty())
            put_all(to[r], wanted[r]);
        if (!from[r].empty())
            recv_.push_back({static_cast<int>(r), std::move(from[r]), {}});
    }
    const std::vector<Bytes> asked = t_.all_to_all(std::move(to));
    send_.clear();
    for (std::size_t r = 0; r < ranks; ++r) {
        std::vector<std::uint64_t> globals;
        Reader(asked[r]).get_all(globals);
        if (globals.empty())
            continue;
        Link l{static_cast<int>(r), {}, {}};
        for (const std::uint64_t g : globals) {
            const std::size_t k = local_of(g);
            if (k == npos || !own_[k])
                throw std::logic_error("parallel: a ghost asked of a rank that does not own it");
            l.disks.push_back(static_cast<std::uint32_t>(k));
        }
        send_.push_back(std::move(l));
    }
    for (std::vector<Link> *links : {&send_, &recv_})
        for (Link &link : *links)
            link.buffer.resize(ghost_fields * link.disks.size());
}

bool Piece::any_moved(bool here) {
    ++traffic_.collectives;
    return t_.any(here);
}

void Piece::redistribute(World &w) {
    deal(Source{w.state(), global_, own_}, true);
}

void Piece::update_ghosts(World &w) {
    auto &p = w.particles;
    std::vector<Transport::Outgoing> out;
    std::vector<Transport::Incoming> in;
    for (Link &l : send_) {
        double *b = l.buffer.data();
        for (const std::uint32_t k : l.disks) {
            *b++ = p.x[k], *b++ = p.z[k], *b++ = p.vx[k], *b++ = p.vz[k];
            *b++ = p.theta[k], *b++ = p.omega[k];
        }
        out.push_back({l.rank, l.buffer.data(), l.buffer.size()});
        traffic_.ghost_bytes += l.buffer.size() * sizeof(double);
        ++traffic_.ghost_messages;
    }
    for (Link &l : recv_)
        in.push_back({l.rank, l.buffer.data(), l.buffer.size()});
    t_.exchange(out, in);
    for (const Link &l : recv_) {
        const double *b = l.buffer.data();
        for (const std::uint32_t k : l.disks) {
            p.x[k] = *b++, p.z[k] = *b++, p.vx[k] = *b++, p.vz[k] = *b++;
            p.theta[k] = *b++, p.omega[k] = *b++;
        }
    }
}

void Piece::step() {
    local_.step();
    ++traffic_.steps;
    // Bonds formed in this step (the schedule's bonds.form_at): the whole world's count is
    // that of every rank's own bonds, those already broken in the step among them.
    if (!bonds_formed_ && local_.bonds().formed()) {
        bonds_formed_ = true;
        std::uint64_t own = 0;
        for (const Bond &b : local_.bonds().bonds())
            own += own_[b.i];
        for (const CrackEvent &e : local_.step_events()) {
            const std::uint64_t g = std::min(global_of_id(e.id_i), global_of_id(e.id_j));
            own += own_[local_of(g)];
        }
        std::array<std::uint64_t, 1> total{own};
        t_.sum(total);
        formed_ = total[0];
        breaks_ = {};
        breaks_here_ = {};
    }
    take_events();
}

// The breaks of this step whose bond's first disk is this piece's (each bond broken is so
// on each rank that holds it, and reported by one).
void Piece::take_events() {
    for (const CrackEvent &e : local_.step_events()) {
        const std::uint64_t a = global_of_id(e.id_i), b = global_of_id(e.id_j);
        const std::uint64_t gi = std::min(a, b), gj = std::max(a, b);
        const std::size_t k = local_of(gi);
        if (k == npos || !own_[k])
            continue;
        pending_.push_back({local_.steps(), gi, gj, e});
        ++breaks_here_[static_cast<std::size_t>(e.mode) - 1];
    }
}

double Piece::max_speed() {
    return t_.max(local_.max_speed());
}

bool Piece::any_blowup() {
    return t_.any(local_.find_blowup().has_value());
}

void Piece::gather(World &whole, std::vector<CrackEvent> &cracks, bool everywhere) {
    const WorldStateView s = local_.state();
    const Extras extras = Extras::of(s);
    Buffers &bf = *buf_;
    // This rank's own disks, the pairs and bonds of which they are the first disk, and its
    // crack events, into kept buffers.
    auto &disks = bf.got_disks;
    auto &pairs = bf.got_pairs;
    auto &bonds = bf.got_bonds;
    disks.clear();
    pairs.clear();
    bonds.clear();
    for (std::size_t k = 0; k < s.particles.size(); ++k)
        if (own_[k])
            disks.push_back(record_of(s, k, global_[k], extras));
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        const PairContact &pc = s.pairs[k];
        if (own_[pc.i])
            pairs.push_back(
                {global_[pc.i], global_[pc.j], pc.s, extras.rolling ? s.pair_rolling[k] : 0.0});
    }
    for (const Bond &b : s.bonds)
        if (own_[b.i])
            bonds.push_back({global_[b.i], global_[b.j], b.dx, b.dz, b.dlen});
    std::vector<EventRecord> events;
    for (const Pending &e : pending_)
        events.push_back({e.step, e.gi, e.gj, e.event});
    pending_.clear();
    t_.sum(breaks_here_);
    for (std::size_t k = 0; k < breaks_.size(); ++k)
        breaks_[k] += breaks_here_[k];
    breaks_here_ = {};
    Bytes &mine = bf.mine;
    mine.clear();
    put_all(mine, disks);
    put_all(mine, pairs);
    put_all(mine, bonds);
    put_all(mine, events);
    disks.clear();
    pairs.clear();
    bonds.clear();
    std::vector<Bytes> &all = bf.all;
    t_.gather(mine, all);
    if (everywhere) { // rank 0's list of every rank's bytes, to all
        Bytes joined;
        for (const Bytes &b : all) {
            put<std::uint64_t>(joined, b.size());
            joined.insert(joined.end(), b.begin(), b.end());
        }
        t_.broadcast(joined);
        all.assign(static_cast<std::size_t>(t_.size()), {});
        Reader in(joined);
        for (Bytes &b : all)
            in.get_all(b);
    }
    if (all.empty()) {
        whole.take_clock(local_);
        return;
    }
    // The whole world's arrays taken out of it, filled and given back (their memory kept).
    WorldState st;
    st.bonds_formed = whole.bonds().formed();
    whole.swap_in(st);
    const std::size_t n = whole_n_;
    size_state(st, n, extras);
    std::vector<EventRecord> got_events;
    std::size_t placed = 0;
    for (const Bytes &b : all) {
        Reader in(b);
        in.get_all(disks);
        in.get_all(pairs);
        in.get_all(bonds);
        in.get_all(got_events);
        for (const DiskRecord &d : disks) {
            if (d.global >= n)
                throw std::logic_error("parallel: a disk beyond the whole world");
            place(st, static_cast<std::size_t>(d.global), d, extras);
        }
        placed += disks.size();
        disks.clear();
    }
    if (placed != n)
        throw std::logic_error("parallel: the pieces do not make the whole world (" +
                               std::to_string(placed) + " of " + std::to_string(n) + " disks)");
    std::sort(pairs.begin(), pairs.end(), by_pair<PairRecord>);
    for (const PairRecord &pr : pairs) {
        st.pairs.push_back(
            {static_cast<std::uint32_t>(pr.gi), static_cast<std::uint32_t>(pr.gj), pr.s});
        if (extras.rolling)
            st.pair_rolling.push_back(pr.rolling);
    }
    std::sort(bonds.begin(), bonds.end(), by_pair<BondRecord>);
    for (const BondRecord &br : bonds)
        st.bonds.push_back({static_cast<std::uint32_t>(br.gi), static_cast<std::uint32_t>(br.gj),
                            br.dx, br.dz, br.dlen});
    pairs.clear();
    bonds.clear();
    std::sort(got_events.begin(), got_events.end(), [](const EventRecord &a, const EventRecord &b) {
        return a.step != b.step ? a.step < b.step : by_pair(a, b);
    });
    for (const EventRecord &e : got_events)
        cracks.push_back(e.event);
    st.wall_on = s.wall_on;
    st.time = s.time;
    st.steps = s.steps;
    st.bonds_formed = s.bonds_formed;
    st.bonds_formed_count = formed_;
    st.breaks = {breaks_[0], breaks_[1], breaks_[2]};
    st.bonds_breakable = s.bonds_breakable;
    whole.swap_in(st);
    whole.take_clock(local_);
}

void Piece::gather_disks(std::span<const std::size_t> disks, World &whole) {
    const auto &p = local_.particles;
    std::vector<ProbeRecord> mine;
    for (const std::size_t g : disks) {
        const std::size_t k = local_of(g);
        if (k == npos || !own_[k])
            continue;
        mine.push_back({g, p.x[k], p.z[k], p.vx[k], p.vz[k], p.theta[k], p.omega[k], p.fx[k],
                        p.fz[k], p.torque[k], p.inv_m[k], p.active[k], p.fixed[k]});
    }
    Bytes b;
    put_all(b, mine);
    std::vector<Bytes> all;
    t_.gather(b, all);
    whole.take_clock(local_); // on every rank: the run's schedule reads the whole world's clock
    if (t_.rank() != 0)
        return;
    auto &q = whole.particles;
    for (const Bytes &from : all) {
        std::vector<ProbeRecord> got;
        Reader(from).get_all(got);
        for (const ProbeRecord &d : got) {
            const auto k = static_cast<std::size_t>(d.global);
            q.x[k] = d.x, q.z[k] = d.z, q.vx[k] = d.vx, q.vz[k] = d.vz;
            q.theta[k] = d.theta, q.omega[k] = d.omega;
            q.fx[k] = d.fx, q.fz[k] = d.fz, q.torque[k] = d.torque;
            q.inv_m[k] = d.inv_m, q.active[k] = d.active, q.fixed[k] = d.fixed;
        }
    }
}

} // namespace mdem
