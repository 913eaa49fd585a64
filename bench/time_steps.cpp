#include "time_steps.hpp"

#include "core/simd.hpp"
#include "parallel/piece.hpp"
#include "parallel/transport.hpp"
#include "run/simulation_impl.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <ctime>
#include <iostream>
#include <vector>

namespace mdem::bench {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

double cpu_seconds_since(std::clock_t c0) {
    return static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
}

// The figures of the window both paths print, in this order, read from the whole world at its
// end: `n` mobile disks stepped `o.steps` times in `sec` seconds of wall time.
nlohmann::ordered_json window_json(const TimeOptions &o, const World &w, std::size_t n, double sec,
                                   double cpu_use, std::uint64_t rebuilds, double stolen_per_step) {
    std::size_t touching = 0;
    for (const auto &pc : w.neighbours().pairs()) {
        const double dx = w.particles.x[pc.j] - w.particles.x[pc.i];
        const double dz = w.particles.z[pc.j] - w.particles.z[pc.i];
        const double rs = w.particles.r[pc.i] + w.particles.r[pc.j];
        touching += (dx * dx + dz * dz < rs * rs) ? 1U : 0U;
    }
    const auto steps = static_cast<double>(o.steps);
    const auto disks = static_cast<double>(n);
    nlohmann::ordered_json j;
    j["code"] = "mdem";
    j["kind"] = kind_name(o.kind);
    j["rolling_friction"] = o.rolling_friction;
    j["disks"] = n;
    j["steps"] = o.steps;
    j["after"] = o.after;
    j["seconds"] = sec;
    j["cpu_use"] = cpu_use;    // below 1: the core was shared
    j["avx2"] = avx2_in_use(); // the vectorised loops' AVX2 versions
    j["particle_steps_per_second"] = disks * steps / std::max(sec, 1e-12);
    j["ns_per_particle_step"] = 1e9 * sec / (disks * steps);
    j["rebuilds"] = rebuilds;
    // Chunks of disks a thread took over from a slower one (core/chunk_queue.hpp), a step.
    j["stolen_chunks_per_step"] = stolen_per_step;
    j["breaks"] = w.bonds().tension_breaks() + w.bonds().shear_breaks();
    j["bonds_per_disk"] = static_cast<double>(w.bonds().bonds().size()) / disks;
    j["pairs_per_disk"] = static_cast<double>(w.neighbours().pairs().size()) / disks;
    j["disk_contacts_per_disk"] = static_cast<double>(touching) / disks;
    j["max_speed"] = w.max_speed();
    double ke = 0.0; // translational, as LAMMPS's compute ke
    for (std::size_t i = 0; i < w.particles.size(); ++i)
        if (!w.particles.fixed[i])
            ke += 0.5 * w.particles.m[i] *
                  (w.particles.vx[i] * w.particles.vx[i] + w.particles.vz[i] * w.particles.vz[i]);
    j["kinetic_energy"] = ke;
    return j;
}

int time_alone(Simulation &sim, const TimeOptions &o) {
    World &w = world_of(sim);
    sim.step(o.after);
    w.profiling = o.profile;
    const std::size_t n = w.particles.mobile_count();
    const auto rebuilds0 = w.neighbours().rebuilds();
    const auto stolen0 = w.stolen_chunks();
    const std::clock_t c0 = std::clock();
    const auto t0 = Clock::now();
    sim.step(o.steps);
    const double sec = seconds_since(t0);
    const double cpu = cpu_seconds_since(c0);
    nlohmann::ordered_json j =
        window_json(o, w, n, sec, cpu / std::max(sec, 1e-12), w.neighbours().rebuilds() - rebuilds0,
                    static_cast<double>(w.stolen_chunks() - stolen0) /
                        static_cast<double>(std::max<std::uint64_t>(o.steps, 1)));
    if (o.profile) {
        nlohmann::ordered_json st;
        for (std::size_t i = 0; i < StageProfile::count; ++i)
            st[StageProfile::names[i]] = w.profile().seconds()[i];
        j["stage_seconds"] = st;
    }
    std::cout << j.dump() << "\n";
    return 0;
}

// The piece's exchange with a clock around each of its calls (a clock read, some 20 ns,
// against steps of a millisecond and more): the skin test's reduction (with the wait for the
// slowest rank), the deals at the rebuilds (the records' all-to-all, the local world restored,
// its neighbour list found, the ghosts' requests' all-to-all) and the ghosts' updates. The
// piece's own exchange again when destroyed.
class TimedExchange final : public PieceExchange {
public:
    explicit TimedExchange(Piece &piece) : piece_(piece) { piece_.world().attach(this); }
    ~TimedExchange() override { piece_.world().attach(&piece_); }
    TimedExchange(const TimedExchange &) = delete;
    TimedExchange &operator=(const TimedExchange &) = delete;

    bool any_moved(bool here) override {
        const auto t0 = Clock::now();
        const bool moved = piece_.any_moved(here);
        skin_test += seconds_since(t0);
        return moved;
    }
    void redistribute(World &w) override {
        const auto t0 = Clock::now();
        piece_.redistribute(w);
        deal += seconds_since(t0);
    }
    void update_ghosts(World &w) override {
        const auto t0 = Clock::now();
        piece_.update_ghosts(w);
        ghost_update += seconds_since(t0);
    }

    double skin_test = 0.0, deal = 0.0, ghost_update = 0.0; // s

private:
    Piece &piece_;
};

// One rank's figures of the window, gathered on rank 0 and printed by rank, under
// "per_rank"; then the rank's seconds per stage (with --profile, under "stage_seconds").
constexpr std::array<const char *, 14> rank_fields = {
    "own",                  // disks, at the end of the window
    "ghosts",               // the others' disks held, at the end
    "ghost_fraction",       // ghosts / own
    "ghost_bytes_per_step", // sent, by the ghosts' updates
    "ghost_messages_per_step",
    "deals_per_step", // redistributions (one at each rebuild of the neighbour list)
    "deal_bytes_per_step",
    "bytes_per_deal",
    "collectives_per_step", // the skin tests' reductions
    "cpu_use",
    "skin_test_seconds", // in the skin test's reduction, over the window (TimedExchange)
    "deal_seconds",
    "ghost_update_seconds",
    "stolen_chunks_per_step",
};
constexpr std::size_t rank_values = rank_fields.size() + StageProfile::count;

Bytes as_bytes(const std::array<double, rank_values> &v) {
    Bytes b(sizeof v);
    std::memcpy(b.data(), v.data(), sizeof v);
    return b;
}

std::array<double, rank_values> from_bytes(const Bytes &b) {
    std::array<double, rank_values> v{};
    if (b.size() != sizeof v)
        throw std::logic_error("mdem_bench_case: a rank's figures of the wrong size");
    std::memcpy(v.data(), b.data(), sizeof v);
    return v;
}

// The seconds of `n` reductions of one flag with nothing else to do, per reduction: what the
// skin test's reduction costs on these processes when no rank waits for another.
double reduction_seconds(Transport &t) {
    constexpr int n = 2000;
    t.any(false);
    const auto t0 = Clock::now();
    for (int k = 0; k < n; ++k)
        t.any(false);
    return seconds_since(t0) / n;
}

// This rank's figures of the window that began at `before` (rank_fields, then the stage
// seconds).
std::array<double, rank_values> rank_figures(const Piece &piece, const PieceTraffic &before,
                                             std::uint64_t stolen0, const TimedExchange &timed,
                                             std::uint64_t window, double cpu_use) {
    const PieceTraffic &after = piece.traffic();
    const World &local = piece.world();
    const double steps = static_cast<double>(std::max<std::uint64_t>(window, 1));
    const auto own = static_cast<double>(piece.own_count());
    const auto ghosts = static_cast<double>(piece.ghost_count());
    const auto deals = static_cast<double>(after.deals - before.deals);
    const auto deal_bytes = static_cast<double>(after.deal_bytes - before.deal_bytes);
    std::array<double, rank_values> v = {
        own,
        ghosts,
        ghosts / std::max(own, 1.0),
        static_cast<double>(after.ghost_bytes - before.ghost_bytes) / steps,
        static_cast<double>(after.ghost_messages - before.ghost_messages) / steps,
        deals / steps,
        deal_bytes / steps,
        deal_bytes / std::max(deals, 1.0),
        static_cast<double>(after.collectives - before.collectives) / steps,
        cpu_use,
        timed.skin_test,
        timed.deal,
        timed.ghost_update,
        static_cast<double>(local.stolen_chunks() - stolen0) / steps,
    };
    for (std::size_t i = 0; i < StageProfile::count; ++i)
        v[rank_fields.size() + i] = local.profile().seconds()[i];
    return v;
}

// On rank 0: the JSON line of the window, from the whole world gathered there and each
// rank's figures (`all`, by rank).
void print_ranks(const TimeOptions &o, const World &whole, std::size_t n, double sec,
                 std::uint64_t rebuilds, const std::vector<Bytes> &all, double reduction) {
    std::vector<std::array<double, rank_values>> ranks;
    for (const Bytes &b : all)
        ranks.push_back(from_bytes(b));
    const auto column = [&](std::size_t f) {
        std::vector<double> v;
        for (const auto &r : ranks)
            v.push_back(r[f]);
        return v;
    };
    const auto sum = [&](const char *name) {
        const auto f = static_cast<std::size_t>(
            std::find_if(rank_fields.begin(), rank_fields.end(),
                         [&](const char *field) { return std::strcmp(field, name) == 0; }) -
            rank_fields.begin());
        double s = 0.0;
        for (const auto &r : ranks)
            s += r[f];
        return s;
    };
    nlohmann::ordered_json j =
        window_json(o, whole, n, sec, sum("cpu_use") / static_cast<double>(ranks.size()), rebuilds,
                    sum("stolen_chunks_per_step"));
    j["ranks"] = ranks.size();
    j["reduction_us"] = 1e6 * reduction;
    nlohmann::ordered_json per;
    for (std::size_t f = 0; f < rank_fields.size(); ++f)
        per[rank_fields[f]] = column(f);
    j["per_rank"] = per;
    if (o.profile) {
        nlohmann::ordered_json st;
        for (std::size_t i = 0; i < StageProfile::count; ++i)
            st[StageProfile::names[i]] = column(rank_fields.size() + i);
        j["stage_seconds"] = st;
    }
    std::cout << j.dump() << "\n";
}

int time_on_ranks(Simulation &sim, const TimeOptions &o, Transport &t) {
    Simulation::Impl &m = Simulation::Access::impl(sim);
    Piece &piece = *m.piece;
    sim.step(o.after);
    m.sync(); // the whole world at the window's start, on rank 0: its mobile disks
    const std::size_t n = world_of(sim).particles.mobile_count();
    piece.world().profiling = o.profile;
    const PieceTraffic before = piece.traffic();
    const auto stolen0 = piece.world().stolen_chunks();
    TimedExchange timed(piece);
    t.any(false); // every rank at the start before the clock
    const std::clock_t c0 = std::clock();
    const auto t0 = Clock::now();
    sim.step(o.steps);
    t.any(false); // and every rank through the window before it stops
    const double sec = seconds_since(t0);
    const double cpu = cpu_seconds_since(c0);
    const auto mine =
        rank_figures(piece, before, stolen0, timed, o.steps, cpu / std::max(sec, 1e-12));
    const double reduction = reduction_seconds(t);
    std::vector<Bytes> all;
    t.gather(as_bytes(mine), all);
    m.sync();
    if (t.rank() == 0)
        print_ranks(o, world_of(sim), n, sec, piece.traffic().deals - before.deals, all, reduction);
    return 0;
}

} // namespace

int time_steps(const TiledPacking &p, const TimeOptions &o) {
    Simulation sim = make_simulation(o.kind, p, o.rolling_friction);
    if (Transport *t = process_transport())
        return time_on_ranks(sim, o, *t);
    return time_alone(sim, o);
}

} // namespace mdem::bench
