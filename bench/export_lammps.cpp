// mdem_bench_case: the mdem side of the LAMMPS comparison (compare_lammps.sh).
//
//   mdem_bench_case prepare (--disks N | --packing FILE [--width W]) --out DIR
//       builds the benchmark packing of N disks (packing.hpp: the deposited strip tiled side
//       by side), or reads FILE (an assembly CSV, as `mdem pack` writes it; its box W wide,
//       by default to its rightmost disk edge), and writes DIR/case.json (box, counts),
//       DIR/lammps.data (LAMMPS data file, atom_style sphere) and DIR/in.lammps (the same
//       case for LAMMPS granular: contact law, walls, floor, gravity, dt, skin);
//   mdem_bench_case time (--disks N | --packing FILE [--width W]) --kind bonded|unbonded
//                        --steps S [--after A] [--profile] [--portable]
//                        [--rolling-friction MU_R]
//       steps mdem on the same packing S times from t = 0 (the paper's case b or a: right
//       wall removed at t = 0) and prints one JSON line: particle-steps per second and what
//       the window contained (neighbour rebuilds, breaks, contacts and bonds per disk);
//       --portable: the vectorised loops' portable versions even where AVX2 is
//       (core/simd.hpp), as on an x86-64 processor without it; --rolling-friction: with
//       the rolling resistance of contact.rolling_friction = MU_R; under mpirun (more than one
//       process) the world cut among the ranks, the line printed by rank 0 with each rank's
//       exchange (time_steps.hpp), the only subcommand that runs there;
//   mdem_bench_case tile
//       makes the benchmark's strip if it is not made yet (packing.hpp: deposited once, on
//       all threads, about half a minute on two cores) and prints its file's path;
//   mdem_bench_case frames (--disks N | --packing FILE [--width W]) --steps S --every K
//                          --out DIR [--cores STEP,WRITER]
//       runs case b S steps with a frame every K steps into DIR (replaced) and prints one
//       JSON line: how long the stepping thread stood still for each frame (frame_stall.hpp);
//   mdem_bench_case roundtrip [--cores A,B]
//       times a cache line's round trip between two cores (two threads pinned to them hand a
//       counter to each other) and prints one JSON line: what each line that crosses between
//       two threads costs, which on a virtual machine moves with where the host puts them;
//   mdem_bench_case host
//       times, on the calling thread, a fixed arithmetic loop (independent chains of multiplies
//       and adds, no memory) and a copy of 64 MB, and prints one JSON line: the host's speed at
//       the time, which on the project's machine moves by up to 1.6 times from one hour to the
//       next (a table's figures compare with another's only at a similar speed).
//
// The LAMMPS case, matched to mdem's (docs: pair_style gran/hooke/history, fix wall/gran):
//   - 2-D: dimension 2, mdem's z is LAMMPS's y, fix enforce2d; z periodic.
//   - Masses: mdem's disks are unit-length cylinders, m = pi r^2 rho. This LAMMPS
//     (29 Sep 2021) sets m = 4/3 pi r^3 * density from the data file in 2-D as in 3-D
//     (AtomVecSphere::data_atom_post), so each disk is given its own density 3 rho / (4 r);
//     the input prints LAMMPS's mass of atom 1 beside mdem's so that the script can check.
//     Moment of inertia: `fix nve/sphere disc` uses m r^2 / 2, as mdem.
//   - Normal force kn delta - meff gamma_n v_n: kn (N/m) is mdem's k_n; mdem's dashpot is
//     c_n = 2 zeta sqrt(m* k_n) for each pair, LAMMPS's meff gamma_n with one gamma_n for all
//     pairs, so gamma_n = 2 zeta sqrt(k_n / m*) for a representative m*: two disks of the mean
//     mass (m* = m / 2) between disks, one (m* = m) at the walls. The same for the tangential
//     dashpot with k_s (dampflag 1); xmu = tan(phi). LAMMPS's normal force is not clamped at
//     zero in this version (mdem's no-tension joint is).
//   - Walls: the left wall and the flat floor as fix wall/gran hooke/history with the same
//     constants; the right wall is removed at t = 0 in mdem, so LAMMPS has none. The rough
//     floor (a row of fixed disks) is a second atom type, frozen (fix freeze), its pairs
//     excluded from the neighbour list, as mdem skips pairs of two fixed disks.
//   - Neighbour list: skin 0.025 m, rebuilt when a disk has moved half the skin (mdem's
//     criterion): neigh_modify delay 0 every 1 check yes.
//   - No bonds: LAMMPS's granular styles have no breakable bond of the paper's kind (the BPM
//     package is newer than Debian's LAMMPS), so the bonded mdem step is compared with
//     unbonded LAMMPS granular, the closest it runs here.
#include "frame_stall.hpp"
#include "packing.hpp"
#include "time_steps.hpp"

#include "core/simd.hpp"
#include "core/threads.hpp"
#include "io/assembly_csv.hpp"
#include "io/atomic_file.hpp"
#include "mdem/version.hpp"
#include "parallel/transport.hpp"
#include "scenario/builder.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace mdem;
using namespace mdem::bench;

namespace {

std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

// Disks that are neither fixed nor lost.
std::size_t mobile(const World &w) {
    return w.particles.mobile_count();
}

std::string lammps_data(const World &w, double rho) {
    const auto &ps = w.particles;
    double xmax = 0.0, zmax = 0.0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
        xmax = std::max(xmax, ps.x[i] + ps.r[i]);
        zmax = std::max(zmax, ps.z[i] + ps.r[i]);
    }
    std::ostringstream o;
    o << "LAMMPS data file: mdem benchmark cliff, " << mobile(w) << " disks on a rough floor of "
      << ps.size() - mobile(w) << " fixed disks (mdem " << mdem::version << " " << mdem::git_hash
      << ")\n\n";
    o << ps.size() << " atoms\n2 atom types\n\n";
    o << "-1.0 " << num(xmax + 1.0) << " xlo xhi\n";
    o << "-1.0 " << num(zmax + 1.0) << " ylo yhi\n";
    o << "-0.5 0.5 zlo zhi\n\n";
    o << "Atoms # sphere\n\n";
    // id type diameter density x y z; density 3 rho / (4 r) gives LAMMPS's sphere mass
    // 4/3 pi r^3 density = pi r^2 rho, mdem's disk mass.
    char line[200];
    for (std::size_t i = 0; i < ps.size(); ++i) {
        const int type = ps.fixed[i] ? 2 : 1;
        std::snprintf(line, sizeof line, "%zu %d %.17g %.17g %.17g %.17g 0\n", i + 1, type,
                      2.0 * ps.r[i], 0.75 * rho / ps.r[i], ps.x[i], ps.z[i]);
        o << line;
    }
    return o.str();
}

std::string lammps_input(const World &w, double rho) {
    const auto &ps = w.particles;
    const ContactLaw &law = w.def().contact;
    double msum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
        if (ps.fixed[i])
            continue;
        msum += ps.m[i];
        ++n;
    }
    const double m_mean = msum / static_cast<double>(n);
    const double m_pair = 0.5 * m_mean; // m* of two mean disks
    const double gn = 2.0 * law.zeta * std::sqrt(law.kn / m_pair);
    const double gt = 2.0 * law.zeta * std::sqrt(law.ks / m_pair);
    const double gnw = 2.0 * law.zeta * std::sqrt(law.kn / m_mean);
    const double gtw = 2.0 * law.zeta * std::sqrt(law.ks / m_mean);
    const std::string pair_args =
        num(law.kn) + " " + num(law.ks) + " " + num(gn) + " " + num(gt) + " " + num(law.mu) + " 1";
    const std::string wall_args = num(law.kn) + " " + num(law.ks) + " " + num(gnw) + " " +
                                  num(gtw) + " " + num(law.mu) + " 1";
    std::ostringstream o;
    o << "# The mdem benchmark cliff in LAMMPS granular (written by mdem_bench_case, mdem "
      << mdem::version << " " << mdem::git_hash << "); see bench/export_lammps.cpp.\n"
      << "# Contact law of mdem: kn " << num(law.kn) << " N/m, ks " << num(law.ks)
      << " N/m, damping ratio zeta " << num(law.zeta) << ", mu " << num(law.mu) << ".\n"
      << "# gamma = 2 zeta sqrt(k / m*), m* = " << num(m_pair) << " kg (two disks of the mean mass "
      << num(m_mean) << " kg) between disks, m* = " << num(m_mean) << " kg at the walls.\n"
      << "# Run with: lmp -in in.lammps -var steps S\n"
      << "units si\n"
      << "dimension 2\n"
      << "atom_style sphere\n"
      << "boundary f fm p\n"
      << "newton off\n"
      << "comm_modify vel yes\n"
      << "atom_modify map array\n"
      << "read_data lammps.data\n"
      << "group soil type 1\n"
      << "group floor type 2\n"
      << "variable m1 equal mass[1]\n"
      << "print \"MASS_CHECK lammps ${m1} mdem " << num(std::numbers::pi * ps.r[0] * ps.r[0] * rho)
      << "\"\n"
      << "neighbor " << num(w.def().skin) << " bin\n"
      << "neigh_modify delay 0 every 1 check yes exclude type 2 2\n"
      << "pair_style gran/hooke/history " << pair_args << "\n"
      << "pair_coeff * *\n"
      << "timestep " << num(w.def().dt) << "\n"
      << "fix frozen floor freeze\n"
      << "fix left soil wall/gran hooke/history " << wall_args << " xplane 0.0 NULL\n"
      << "fix bottom soil wall/gran hooke/history " << wall_args << " yplane 0.0 NULL\n"
      << "fix grav soil gravity " << num(-w.def().gz) << " vector 0 -1 0\n"
      << "fix move soil nve/sphere disc\n"
      << "fix planar all enforce2d\n"
      << "compute ke soil ke\n"
      << "thermo_style custom step c_ke\n"
      << "thermo ${steps}\n"
      << "thermo_modify lost ignore\n"
      << "run ${steps}\n"
      << "variable ke equal c_ke\n"
      << "print \"KE_END ${ke}\"\n";
    return o.str();
}

int prepare(const TiledPacking &p, const fs::path &out) {
    const World w = make_world(StepKind::unbonded, p);
    fs::create_directories(out);
    const double rho = bench_scenario(StepKind::unbonded, p.width).packing.density;
    write_file_atomic(out / "lammps.data", lammps_data(w, rho));
    write_file_atomic(out / "in.lammps", lammps_input(w, rho));
    nlohmann::ordered_json j;
    j["disks"] = p.disks.size();
    j["floor_grains"] = w.particles.size() - p.disks.size();
    j["width"] = p.width;
    j["height"] = p.height;
    j["tiles"] = p.tiles;
    j["tile_disks"] = p.tile_disks;
    j["packing"] = p.source;
    j["stability_limit_dt"] = stability_limit(w).dt;
    j["dt"] = w.def().dt;
    write_file_atomic(out / "case.json", j.dump(2) + "\n");
    std::cout << j.dump() << "\n";
    return 0;
}

// Pins the calling thread to one core.
void pin_to(int core) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(core, &set);
    if (pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0)
        throw std::runtime_error("cannot run a thread on core " + std::to_string(core));
}

// Prints j with the median, the least and the most of the rounds' values under the keys.
void print_spread(nlohmann::ordered_json j, std::vector<double> values, const char *median,
                  const char *least, const char *most) {
    std::sort(values.begin(), values.end());
    j[median] = values[values.size() / 2];
    j[least] = values.front();
    j[most] = values.back();
    std::cout << j.dump() << "\n";
}

int roundtrip(const std::vector<int> &cores) {
    constexpr int trips = 200000, rounds = 7;
    alignas(64) std::atomic<int> turn{0};
    alignas(64) std::atomic<int> started{0}; // 1: the other thread is pinned, -1: it cannot be
    std::vector<double> ns;
    pin_to(cores[0]);
    for (int round = 0; round < rounds; ++round) {
        turn = 0;
        started = 0;
        std::thread other([&] {
            try {
                pin_to(cores[1]);
            } catch (const std::exception &) {
                started = -1;
                return;
            }
            started = 1;
            for (int k = 0; k < trips; ++k) {
                while (turn.load(std::memory_order_acquire) != 2 * k + 1) {
                }
                turn.store(2 * k + 2, std::memory_order_release);
            }
        });
        while (started.load() == 0) {
        }
        if (started.load() < 0) {
            other.join();
            throw std::runtime_error("cannot run a thread on core " + std::to_string(cores[1]));
        }
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < trips; ++k) {
            turn.store(2 * k + 1, std::memory_order_release);
            while (turn.load(std::memory_order_acquire) != 2 * k + 2) {
            }
        }
        const auto t1 = std::chrono::steady_clock::now();
        other.join();
        ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / trips);
    }
    nlohmann::ordered_json j;
    j["cores"] = cores;
    print_spread(j, ns, "roundtrip_ns", "min_ns", "max_ns");
    return 0;
}

// What a step's threads cost when they do nothing: the pass's OpenMP region (its start and
// its end) with the two barriers of a pass in it, on the step's threads (OMP_NUM_THREADS),
// per step. A two-thread step can be no faster than half the one-thread step plus this.
int sync_cost() {
    constexpr int steps = 20000, rounds = 7;
    const int threads = thread_count();
    std::vector<double> us;
    for (int round = 0; round < rounds; ++round) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < steps; ++k)
            in_threads(threads, [] {
#pragma omp barrier
#pragma omp barrier
            });
        const std::chrono::duration<double, std::micro> took =
            std::chrono::steady_clock::now() - t0;
        us.push_back(took.count() / steps);
    }
    nlohmann::ordered_json j;
    j["threads"] = threads;
    print_spread(j, us, "sync_us_per_step", "min_us", "max_us");
    return 0;
}

// The host's speed: G multiply-adds a second in 16 independent chains (nothing loaded or
// stored: the clock rate), and GB/s of a 64 MB copy (read and written: the memory), each the
// median of 7 rounds.
int host_speed() {
    constexpr int rounds = 7;
    constexpr std::size_t chains = 16, iterations = 20000000, bytes = std::size_t{64} << 20;
    std::vector<double> gops, gbs;
    std::vector<unsigned char> from(bytes, 1), to(bytes, 0);
    double sink = 0.0;
    for (int round = 0; round < rounds; ++round) {
        std::array<double, chains> a{};
        for (std::size_t c = 0; c < chains; ++c)
            a[c] = 1.0 + 1e-9 * static_cast<double>(c);
        const double m = sink > 1e300 ? 1.0 : 0.9999999, add = 1e-7; // not known at compile time
        const auto t0 = std::chrono::steady_clock::now();
        for (std::size_t k = 0; k < iterations; ++k)
            for (std::size_t c = 0; c < chains; ++c)
                a[c] = a[c] * m + add;
        const auto t1 = std::chrono::steady_clock::now();
        for (const double v : a)
            sink += v;
        std::memcpy(to.data(), from.data(), bytes);
        const auto t2 = std::chrono::steady_clock::now();
        from[static_cast<std::size_t>(round)] = to[bytes - 1 - static_cast<std::size_t>(round)];
        gops.push_back(static_cast<double>(chains * iterations) * 1e-9 /
                       std::chrono::duration<double>(t1 - t0).count());
        gbs.push_back(static_cast<double>(bytes) * 1e-9 /
                      std::chrono::duration<double>(t2 - t1).count());
    }
    std::sort(gops.begin(), gops.end());
    std::sort(gbs.begin(), gbs.end());
    nlohmann::ordered_json j;
    j["multiply_adds_g_per_s"] = gops[rounds / 2];
    j["copy_gb_per_s"] = gbs[rounds / 2];
    j["check"] = sink; // keeps the loop's result alive
    std::cout << j.dump() << "\n";
    return 0;
}

} // namespace

int main(int argc, char **argv) {
    // Started by mpirun on more than one process: `time` steps the world cut among them.
    const ProcessGroup processes(argc, argv);
    CLI::App cli{"mdem_bench_case: the benchmark packing for the LAMMPS comparison, and mdem's "
                 "timing on it (bench/compare_lammps.sh)",
                 "mdem_bench_case"};
    cli.require_subcommand(1);
    std::size_t disks = 0;
    std::string out, kind = "bonded", packing;
    double width = 0.0;
    std::uint64_t steps = 1000, after = 0;
    bool profile = false;
    const CLI::Validator at_least_one(
        [](std::string &v) {
            return v.find_first_not_of("0123456789") == std::string::npos &&
                           v.find_first_not_of('0') != std::string::npos
                       ? std::string{}
                       : "give a whole number of at least 1, not " + v;
        },
        "N >= 1");
    // The packing: the benchmark's of N disks, or an assembly CSV.
    const auto packing_options = [&](CLI::App *sub) {
        auto *d = sub->add_option("--disks", disks, "Disks of the benchmark packing")
                      ->check(at_least_one);
        auto *f = sub->add_option("--packing", packing,
                                  "An assembly CSV (as mdem pack writes it) instead")
                      ->check(CLI::ExistingFile)
                      ->excludes(d);
        sub->add_option("--width", width,
                        "The box width for --packing, m (default: its rightmost disk edge)")
            ->check(CLI::PositiveNumber)
            ->needs(f);
    };
    auto *prep = cli.add_subcommand("prepare", "Build the packing and write the LAMMPS case");
    packing_options(prep);
    prep->add_option("--out", out, "Directory to write")->required();
    auto *tim = cli.add_subcommand("time", "Step mdem on a prepared packing and time it");
    packing_options(tim);
    tim->add_option("--kind", kind, "bonded (case b) or unbonded (case a)")
        ->check(CLI::IsMember({"bonded", "unbonded"}));
    tim->add_option("--steps", steps, "Steps to time")->required()->check(CLI::NonNegativeNumber);
    tim->add_flag("--profile", profile, "Add the time per stage");
    bool portable = false;
    tim->add_flag("--portable", portable,
                  "The vectorised loops' portable versions, even where the processor has AVX2");
    tim->add_option("--after", after,
                    "Untimed steps before the timed ones (the state of a run under way)")
        ->check(CLI::NonNegativeNumber);
    double rolling_friction = 0.0;
    tim->add_option("--rolling-friction", rolling_friction,
                    "contact.rolling_friction, mu_r of the rolling resistance (default 0: none)")
        ->check(CLI::NonNegativeNumber);
    auto *fr = cli.add_subcommand(
        "frames", "Time the stepping thread's stall for each frame of a run directory");
    packing_options(fr);
    std::uint64_t every = 100;
    std::vector<int> frame_cores;
    fr->add_option("--steps", steps, "Steps to run")->required()->check(at_least_one);
    fr->add_option("--every", every, "Steps between frames")->check(at_least_one);
    fr->add_option("--out", out, "The run directory to write (replaced)")->required();
    fr->add_option("--cores", frame_cores, "The stepping thread's core, the writer's")
        ->expected(2)
        ->delimiter(',')
        ->check(CLI::NonNegativeNumber);
    auto *tile = cli.add_subcommand(
        "tile", "Make the benchmark's deposited strip if it is not made yet; print its file");
    std::vector<int> cores{0, 1};
    auto *rt = cli.add_subcommand("roundtrip", "Time a cache line's round trip between two cores");
    rt->add_option("--cores", cores, "The two cores")
        ->expected(2)
        ->delimiter(',')
        ->check(CLI::NonNegativeNumber);
    auto *sy = cli.add_subcommand(
        "sync", "Time a step's thread synchronisation without work (a region and two barriers)");
    auto *host = cli.add_subcommand(
        "host", "Time a fixed arithmetic loop and a memory copy: the host's speed at the time");
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError &e) {
        return cli.exit(e) == 0 ? 0 : 2;
    }
    Transport *ranks = process_transport();
    if (ranks && !tim->parsed()) {
        if (ranks->rank() == 0)
            std::cerr << "mdem_bench_case: error: only `time` runs across processes (mpirun); "
                         "run the others as one process\n";
        return 2;
    }
    const bool with_packing = prep->parsed() || tim->parsed() || fr->parsed();
    if (with_packing && disks == 0 && packing.empty()) {
        std::cerr << "mdem_bench_case: error: give --disks N or --packing FILE\n";
        return 2;
    }
    // The packing's file and width are input: their errors are the user's (exit code 2).
    TiledPacking p;
    if (with_packing) {
        // Across processes the strip is deposited (when its file is not there yet) by rank 0
        // alone, the others waiting; then each reads it.
        if (ranks && packing.empty()) {
            bool failed = false;
            if (ranks->rank() == 0)
                try {
                    bench_tile();
                } catch (const std::exception &e) {
                    std::cerr << "mdem_bench_case: error: " << e.what() << "\n";
                    failed = true;
                }
            if (ranks->any(failed))
                return 1;
        }
        try {
            p = packing.empty() ? bench_packing(disks) : file_packing(packing, width);
        } catch (const std::exception &e) {
            std::cerr << "mdem_bench_case: error: " << e.what() << "\n";
            return packing.empty() ? 1 : 2;
        }
    }
    try {
        if (prep->parsed())
            return prepare(p, out);
        if (fr->parsed())
            return time_frames(p, steps, every, out, frame_cores);
        if (rt->parsed()) {
            if (cores[0] == cores[1]) {
                std::cerr << "mdem_bench_case: error: --cores: give two different cores\n";
                return 2;
            }
            return roundtrip(cores);
        }
        if (sy->parsed())
            return sync_cost();
        if (host->parsed())
            return host_speed();
        if (tile->parsed()) {
            const Assembly strip = bench_tile();
            std::cout << tile_file().string() << "\n";
            return strip.size() > 0 ? 0 : 1;
        }
        if (portable)
            use_avx2(false);
        const TimeOptions o{kind == "bonded" ? StepKind::bonded : StepKind::unbonded, steps, after,
                            profile, rolling_friction};
        return time_steps(p, o);
    } catch (const BuildError &e) {
        // The scenario refused the disks (a dt above their stability limit): for a packing
        // file, the user's input.
        std::cerr << "mdem_bench_case: error: " << e.what() << "\n";
        return packing.empty() ? 1 : 2;
    } catch (const std::exception &e) {
        std::cerr << "mdem_bench_case: error: " << e.what() << "\n";
        if (ranks) // the others may wait on this one: all of them taken down
            ProcessGroup::abort(1);
        return 1;
    }
}
