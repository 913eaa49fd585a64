#include "run_driver.hpp"

#include "analysis/deposit.hpp"
#include "core/threads.hpp"
#include "io/assembly_csv.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/number_text.hpp"
#include "mdem/version.hpp"
#include "parallel/grid.hpp"
#include "parallel/transport.hpp"
#include "render/frame.hpp"
#include "render/renderer.hpp"
#include "run/run_directory.hpp"
#include "run/simulation_impl.hpp"
#include "scenario/builder.hpp"
#include "scenario/resources.hpp"
#include "scenario/scenario_loader.hpp"
#include "scenario/schema.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string_view>
#include <unistd.h>

namespace fs = std::filesystem;

namespace mdem::app {

namespace {

bool stderr_is_terminal() {
    return isatty(STDERR_FILENO) == 1;
}

// A line of progress on a terminal, redrawn in place at most twice a second; nothing when
// standard error is a log file or a pipe.
class Progress {
public:
    explicit Progress(bool enabled) : on_(enabled && stderr_is_terminal()) {}
    void show(const std::string &text) {
        if (!on_)
            return;
        const auto now = std::chrono::steady_clock::now();
        if (now - last_ < std::chrono::milliseconds(500))
            return;
        last_ = now;
        std::fprintf(stderr, "\r\033[K%s", text.c_str());
        std::fflush(stderr);
        dirty_ = true;
    }
    void done() {
        if (on_ && dirty_)
            std::fprintf(stderr, "\r\033[K");
        dirty_ = false;
    }

private:
    bool on_;
    bool dirty_ = false;
    std::chrono::steady_clock::time_point last_{};
};

// Run by mpirun, every process meets the same bad input: rank 0 alone says so.
bool speaks() {
    return ProcessGroup::rank() == 0;
}

int report_error(const std::exception &e) {
    if (speaks())
        std::cerr << "mdem: error: " << e.what() << "\n";
    return 2;
}

// A failure while building or writing: a write that failed (exit code 1), or input refused
// (exit code 2).
int report_failure(const std::exception &e) {
    const bool io = dynamic_cast<const IoError *>(&e) != nullptr ||
                    dynamic_cast<const fs::filesystem_error *>(&e) != nullptr;
    if (!io)
        return report_error(e);
    if (speaks())
        std::cerr << "mdem: error: " << e.what() << "\n";
    return 1;
}

// output.render_window must show a disk of the assembly the run starts from: a window beside
// the model would draw empty pictures for the whole run. Throws ScenarioError.
void check_render_window(const Simulation &sim) {
    const Scenario &s = sim.scenario();
    if (s.output.render_window.empty())
        return;
    const std::array<double, 4> w = parse_window(s.output.render_window);
    const RenderFrame f = frame_from_world(world_of(sim), {});
    if (disks_in(f, {w[0], w[1], w[2], w[3]}) > 0)
        return;
    double x0 = 0.0, x1 = 0.0, z0 = 0.0, z1 = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i) {
        x0 = i == 0 ? f.x[i] - f.r[i] : std::min(x0, f.x[i] - f.r[i]);
        x1 = i == 0 ? f.x[i] + f.r[i] : std::max(x1, f.x[i] + f.r[i]);
        z0 = i == 0 ? f.z[i] - f.r[i] : std::min(z0, f.z[i] - f.r[i]);
        z1 = i == 0 ? f.z[i] + f.r[i] : std::max(z1, f.z[i] + f.r[i]);
    }
    throw ScenarioError(s.path + ": output.render_window: no disk lies in \"" +
                        s.output.render_window + "\" (the disks lie within x " +
                        fixed_decimals(x0, 2) + " to " + fixed_decimals(x1, 2) + " m, z " +
                        fixed_decimals(z0, 2) + " to " + fixed_decimals(z1, 2) + " m)");
}

} // namespace

namespace {

volatile std::sig_atomic_t g_signal = 0;
std::atomic<Simulation *> g_sim{nullptr}; // set while a run steps
extern "C" void on_signal(int sig) {
    g_signal = sig;
    if (Simulation *sim = g_sim.load(std::memory_order_relaxed))
        sim->request_stop(); // an atomic store: safe in a handler
}

// While a run steps, Ctrl-C and SIGTERM ask it to stop at the end of the step.
class SignalGuard {
public:
    explicit SignalGuard(Simulation &sim) {
        g_signal = 0;
        g_sim = &sim;
        struct sigaction sa {};
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, &old_int_);
        sigaction(SIGTERM, &sa, &old_term_);
    }
    ~SignalGuard() {
        sigaction(SIGINT, &old_int_, nullptr);
        sigaction(SIGTERM, &old_term_, nullptr);
        g_sim = nullptr;
    }
    SignalGuard(const SignalGuard &) = delete;
    SignalGuard &operator=(const SignalGuard &) = delete;

private:
    struct sigaction old_int_ {
    }, old_term_{};
};

// The scenario, its run directory and its simulation: new (packed, built, stabilised) or
// resumed from its checkpoint. Each returns 0, or the exit code of what it refused.
struct Prepared {
    fs::path dir;
    std::optional<Simulation> sim;
};

int prepare_new(const RunOptions &opt, Progress &progress, Prepared &p) {
    Scenario s;
    try {
        s = load_scenario(opt.scenario, opt.sets);
        p.dir = !opt.out_dir.empty()    ? fs::path(opt.out_dir)
                : !s.output.dir.empty() ? fs::path(s.output.dir)
                                        : fs::path("runs") / s.name;
        check_run_directory(p.dir, opt.overwrite); // fail early, before any packing work
        if (opt.force) {
            try {
                check_resources(s, p.dir);
            } catch (const ScenarioError &e) {
                std::cerr << "mdem: warning: " << e.what() << " (forced)\n";
            }
        } else {
            check_resources(s, p.dir);
        }
    } catch (const std::exception &e) {
        return report_error(e);
    }
    try {
        SimulationOptions so;
        so.force = opt.force;
        so.progress = [&](std::string_view stage, double t, double v) {
            progress.show(std::string(stage) + ": t = " + fixed_decimals(t, 2) +
                          " s, largest speed " + fixed_decimals(v, 4) + " m/s");
        };
        p.sim.emplace(std::move(s), so);
        progress.done();
        check_render_window(*p.sim);
        if (speaks()) { // rank 0 writes the run directory
            prepare_run_directory(p.dir, opt.overwrite);
            write_file_atomic(p.dir / "scenario.toml", resolved_scenario_text(p.sim->scenario()));
        }
    } catch (const std::exception &e) {
        progress.done();
        return report_failure(e);
    }
    for (const auto &warn : p.sim->warnings())
        if (speaks())
            std::cerr << "mdem: warning: " << warn << "\n";
    return 0;
}

int prepare_resume(const RunOptions &opt, Prepared &p) {
    try {
        p.dir = opt.resume;
        const fs::path ckpt = p.dir / "checkpoint.bin";
        if (!fs::exists(ckpt))
            throw ScenarioError(p.dir.string() + ": no checkpoint.bin to resume from");
        if (fs::exists(p.dir / "summary.json"))
            throw ScenarioError(p.dir.string() + ": the run is already complete (summary.json)");
        p.sim.emplace(ResumeFrom{p.dir / "scenario.toml", ckpt});
    } catch (const std::exception &e) {
        return report_error(e);
    }
    return 0;
}

void print_profile(const World &w, double wall) {
    const auto &prof = w.profile();
    double sum = 0.0;
    for (double v : prof.seconds())
        sum += v;
    std::cerr << "stage profile (" << w.steps() << " steps, " << fixed_decimals(wall, 3)
              << " s wall):\n";
    for (std::size_t i = 0; i < StageProfile::count; ++i)
        std::cerr << "  " << StageProfile::names[i] << ": " << fixed_decimals(prof.seconds()[i], 4)
                  << " s (" << fixed_decimals(100.0 * prof.seconds()[i] / std::max(sum, 1e-12), 1)
                  << " %)\n";
}

} // namespace

int run_command(const RunOptions &opt) {
    // A write past a file-size limit must fail as an error, not kill the process.
    std::signal(SIGXFSZ, SIG_IGN);
    set_thread_count(opt.threads);
    if (!opt.processors.empty()) {
        const int px = opt.processors[0], pz = opt.processors[1];
        if (px * pz != ProcessGroup::size())
            return report_error(ScenarioError(
                "--processors " + std::to_string(px) + "," + std::to_string(pz) + ": " +
                std::to_string(px * pz) + " pieces for " + std::to_string(ProcessGroup::size()) +
                " processes (mpirun -np " + std::to_string(px * pz) + ")"));
        request_grid_shape({px, pz});
    }
    Progress progress(!opt.quiet && speaks());
    Prepared p;
    if (const int rc = opt.resume.empty() ? prepare_new(opt, progress, p) : prepare_resume(opt, p))
        return rc;
    Simulation &sim = *p.sim;
    const Scenario &s = sim.scenario();
    world_of(sim).profiling = opt.profile;
    const double dt = s.run.dt;
    const std::uint64_t total = sim.total_steps();
    try {
        // Run by mpirun, rank 0 writes the results from the whole state gathered from all.
        std::optional<RunDirectory> dir;
        if (speaks())
            dir.emplace(p.dir);
        try {
            if (dir)
                sim.add_observer(*dir); // on resume, takes back its state from the checkpoint
        } catch (const CheckpointError &e) {
            return report_error(e); // a checkpoint that does not read is bad input
        }
        RunControl control;
        control.checkpoint = p.dir / "checkpoint.bin";
        control.stop_at_step = opt.stop_at > 0.0
                                   ? static_cast<std::uint64_t>(std::llround(opt.stop_at / dt))
                                   : std::uint64_t{0};
        control.progress = [&](const Simulation &run, double rate) {
            progress.show(
                "t = " + fixed_decimals(run.time(), 3) + " / " + fixed_decimals(s.run.duration, 3) +
                " s   " + fixed_decimals(rate, 0) + " steps/s   ETA " +
                fixed_decimals(static_cast<double>(total - run.steps()) / rate, 0) + " s");
        };
        RunEnd end;
        {
            SignalGuard guard(sim);
            end = sim.run(control);
        }
        progress.done();
        if (!speaks())
            return end == RunEnd::blew_up    ? 3
                   : end != RunEnd::finished ? (g_signal ? 128 + g_signal : 4)
                                             : 0;
        if (end == RunEnd::blew_up) {
            std::cerr << "mdem: error: " << sim.blowup()->text() << ". The state is in "
                      << (p.dir / "blowup.vtp").string() << "\n";
            return 3;
        }
        if (end != RunEnd::finished) {
            const int sig = g_signal;
            std::cerr << "mdem: "
                      << (sig == SIGINT ? "interrupted"
                          : sig         ? "terminated"
                                        : "stopped")
                      << " at t = " << fixed_decimals(sim.time(), 4) << " s (step " << sim.steps()
                      << " of " << total << "); the outputs so far and a checkpoint are in "
                      << p.dir.string() << "\nmdem: continue with: mdem run --resume "
                      << p.dir.string() << "\n";
            return sig ? 128 + sig : 4;
        }
        const World &w = world_of(sim);
        if (opt.profile)
            print_profile(w, sim.wall_seconds());
        if (!opt.quiet) {
            const double level = floor_level(s);
            std::cout << "mdem: " << w.particles.mobile_count() << " disks, " << w.steps()
                      << " steps in " << fixed_decimals(sim.wall_seconds(), 2)
                      << " s; deposit angle "
                      << fixed_decimals(deposit_angle(w.particles, level).angle_deg, 1)
                      << " deg, runout " << fixed_decimals(runout(w.particles, level), 2)
                      << " m\nmdem: results in " << p.dir.string() << "\n";
        }
    } catch (const std::exception &e) {
        progress.done();
        std::cerr << "mdem: error: " << e.what() << "\n";
        if (ProcessGroup::size() > 1) {
            // One process failed: every process goes down with it, the last checkpoint (written
            // whole, atomically) left as it was.
            std::cerr << "mdem: error: on rank " << ProcessGroup::rank() << " of "
                      << ProcessGroup::size() << "; stopping every rank\n";
            ProcessGroup::abort(1);
        }
        return 1;
    }
    return 0;
}

namespace {

// The scenario `mdem pack` builds: the file's, or with --settle the assembly file in place of
// its packing, relaxed (packing.relax). Without a scenario file the defaults hold, in a box as
// wide as the assembly (unless --set packing.width is given); --set comes last and wins.
Scenario pack_scenario(const PackOptions &opt) {
    if (opt.settle.empty())
        return load_scenario(opt.scenario, opt.sets);
    std::vector<std::string> sets = {"packing.method=file", "packing.file=" + opt.settle,
                                     "packing.relax=true"};
    if (opt.scenario.empty()) {
        double width = 0.0;
        try {
            const Assembly a = read_assembly_csv(opt.settle);
            for (std::size_t i = 0; i < a.size(); ++i)
                width = std::max(width, a.x[i] + a.r[i]);
        } catch (const IoError &e) {
            throw ScenarioError(e.what()); // a bad assembly file is bad input
        }
        sets.push_back("packing.width=" + schema::format_number(width));
    }
    sets.insert(sets.end(), opt.sets.begin(), opt.sets.end());
    return opt.scenario.empty() ? scenario_from_string("", "defaults", sets)
                                : load_scenario(opt.scenario, sets);
}

} // namespace

int pack_command(const PackOptions &opt) {
    Progress progress(!opt.quiet);
    try {
        const Scenario s = pack_scenario(opt);
        if (fs::exists(opt.out_file) && !opt.overwrite)
            throw ScenarioError(opt.out_file + ": the file exists; give --overwrite to replace it");
        std::vector<std::string> warnings;
        const Assembly a = make_assembly(
            s,
            [&](double t, double v) {
                progress.show("settling: t = " + fixed_decimals(t, 2) + " s, largest speed " +
                              fixed_decimals(v, 4) + " m/s");
            },
            opt.force, &warnings);
        progress.done();
        for (const auto &warn : warnings)
            std::cerr << "mdem: warning: " << warn << "\n";
        double top = 0.0;
        for (std::size_t i = 0; i < a.size(); ++i)
            top = std::max(top, a.z[i] + a.r[i]);
        AtomicFileWriter out(opt.out_file);
        out.write("# mdem " + std::string(mdem::version) + " packing of " +
                  (opt.settle.empty() ? s.path : opt.settle + ", settled") + "\n");
        write_assembly_csv(out, a);
        out.commit();
        if (!opt.quiet)
            std::cout << "mdem: " << a.size() << " disks, top at " << fixed_decimals(top, 3)
                      << " m, in " << opt.out_file << "\n";
    } catch (const std::exception &e) {
        progress.done();
        return report_failure(e);
    }
    return 0;
}

} // namespace mdem::app
