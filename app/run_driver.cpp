#include "run_driver.hpp"

#include "recorder.hpp"

#include "analysis/deposit.hpp"
#include "io/assembly_csv.hpp"
#include "io/atomic_file.hpp"
#include "mdem/version.hpp"
#include "scenario/builder.hpp"
#include "scenario/scenario_loader.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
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

std::string fixed(double v, int digits) {
    std::ostringstream o;
    o.setf(std::ios::fixed);
    o.precision(digits);
    o << v;
    return o.str();
}

std::string resolved_scenario(const Scenario &s) {
    return "# Resolved scenario of this run: every key, defaults filled in.\n# mdem " +
           std::string(mdem::version) + " (" + mdem::git_hash + "), from " + s.path + "\n" +
           scenario_to_toml(s);
}

// Refuses to replace an existing, non-empty directory unless asked; with --overwrite it
// removes it, but only if it looks like a run directory of ours.
void prepare_run_dir(const fs::path &dir, bool overwrite) {
    if (!fs::exists(dir))
        return;
    if (!fs::is_directory(dir))
        throw ScenarioError(dir.string() + ": the output path exists and is not a directory");
    if (fs::is_empty(dir))
        return;
    if (!overwrite)
        throw ScenarioError(dir.string() +
                            ": the run directory exists and is not empty; choose another "
                            "with -o, or give --overwrite to replace it");
    if (!fs::exists(dir / "scenario.toml") && !fs::exists(dir / "summary.json"))
        throw ScenarioError(dir.string() +
                            ": --overwrite refused: the directory does not look like an mdem "
                            "run directory (no scenario.toml or summary.json)");
    fs::remove_all(dir);
}

int report_error(const std::exception &e) {
    std::cerr << "mdem: error: " << e.what() << "\n";
    return 2;
}

} // namespace

int run_command(const RunOptions &opt) {
    Scenario s;
    fs::path dir;
    try {
        s = load_scenario(opt.scenario, opt.sets);
        dir = !opt.out_dir.empty()    ? fs::path(opt.out_dir)
              : !s.output.dir.empty() ? fs::path(s.output.dir)
                                      : fs::path("runs") / s.name;
        if (fs::exists(dir) && !fs::is_empty(dir) && !opt.overwrite)
            prepare_run_dir(dir, false); // fail early, before any packing work
    } catch (const std::exception &e) {
        return report_error(e);
    }

    Progress progress(!opt.quiet);
    Assembly assembly;
    std::optional<BuiltWorld> built;
    std::vector<std::size_t> probes;
    std::vector<std::string> warnings;
    try {
        assembly = make_assembly(
            s,
            [&](double t, double v) {
                progress.show("settling the packing: t = " + fixed(t, 2) + " s, largest speed " +
                              fixed(v, 4) + " m/s");
            },
            opt.force, &warnings);
        progress.done();
        built.emplace(build_world(s, assembly, opt.force, [&](double t, double v) {
            progress.show("stabilising: t = " + fixed(t, 2) + " s, largest speed " + fixed(v, 4) +
                          " m/s");
        }));
        progress.done();
        probes = resolve_probes(s, built->world);
        prepare_run_dir(dir, opt.overwrite);
    } catch (const std::exception &e) {
        progress.done();
        return report_error(e);
    }
    World &w = built->world;
    w.profiling = opt.profile;
    warnings.insert(warnings.end(), built->warnings.begin(), built->warnings.end());
    for (const auto &warn : warnings)
        std::cerr << "mdem: warning: " << warn << "\n";

    const double dt = s.run.dt;
    const auto total = static_cast<std::uint64_t>(std::llround(s.run.duration / dt));
    const double level = floor_level(s);

    try {
        fs::create_directories(dir / "snapshots");
        write_file_atomic(dir / "scenario.toml", resolved_scenario(s));
        Recorder rec(dir, s, probes);
        rec.start(w);

        const auto t0 = std::chrono::steady_clock::now();
        for (std::uint64_t k = 1; k <= total; ++k) {
            w.step();
            rec.after_step(w);
            if ((k & 255U) == 0) {
                const double el =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                const double rate = static_cast<double>(k) / std::max(el, 1e-9);
                progress.show("t = " + fixed(w.time(), 3) + " / " + fixed(s.run.duration, 3) +
                              " s   " + fixed(rate, 0) + " steps/s   ETA " +
                              fixed(static_cast<double>(total - k) / rate, 0) + " s");
            }
        }
        progress.done();
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

        rec.finish(w);
        if (s.output.final_csv)
            write_file_atomic(dir / "final.csv", assembly_to_csv(assembly_from_store(w.particles)));

        const SurfaceFit fit = deposit_angle(w.particles, level);
        const auto n = w.particles.mobile_count();
        nlohmann::ordered_json j;
        j["particles"] = n;
        j["steps"] = w.steps();
        j["sim_time"] = w.time();
        j["wall_seconds"] = wall;
        j["particle_steps_per_second"] =
            static_cast<double>(n) * static_cast<double>(w.steps()) / std::max(wall, 1e-12);
        j["kinetic_energy"] = w.kinetic_energy();
        j["runout"] = runout(w.particles, level);
        j["deposit_angle_deg"] = fit.angle_deg;
        j["deposit_fit"] = {{"x_from", fit.x_from},
                            {"x_to", fit.x_to},
                            {"columns", fit.points},
                            {"height_max", fit.height_max}};
        const BlockStats blocks = rec.blocks(w);
        j["bonds_formed"] = w.bonds().formed_count();
        j["bonds_intact"] = w.bonds().bonds().size();
        j["cracks_tension"] = w.bonds().tension_breaks();
        j["cracks_shear"] = w.bonds().shear_breaks();
        j["blocks"] = w.bonds().formed() ? blocks.blocks : 0;
        j["largest_block_fraction"] = w.bonds().formed() ? blocks.largest_fraction : 0.0;
        j["contacts"] = w.contact_count();
        j["lost"] = w.lost_count();
        j["floor"] = s.box.floor;
        j["dt"] = dt;
        j["stability_limit_dt"] = built->limit.dt;
        j["version"] = mdem::version;
        j["git_hash"] = mdem::git_hash;
        write_file_atomic(dir / "summary.json", j.dump(2) + "\n");

        if (opt.profile) {
            const auto &prof = w.profile();
            double sum = 0.0;
            for (double v : prof.seconds)
                sum += v;
            std::cerr << "stage profile (" << w.steps() << " steps, " << fixed(wall, 3)
                      << " s wall):\n";
            for (std::size_t i = 0; i < StageProfile::count; ++i)
                std::cerr << "  " << StageProfile::names[i] << ": " << fixed(prof.seconds[i], 4)
                          << " s (" << fixed(100.0 * prof.seconds[i] / std::max(sum, 1e-12), 1)
                          << " %)\n";
        }
        if (!opt.quiet)
            std::cout << "mdem: " << n << " disks, " << w.steps() << " steps in " << fixed(wall, 2)
                      << " s; deposit angle " << fixed(fit.angle_deg, 1) << " deg, runout "
                      << fixed(runout(w.particles, level), 2) << " m\nmdem: results in "
                      << dir.string() << "\n";
    } catch (const IoError &e) {
        progress.done();
        std::cerr << "mdem: error: " << e.what() << "\n";
        return 1;
    } catch (const fs::filesystem_error &e) {
        progress.done();
        std::cerr << "mdem: error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}

int pack_command(const PackOptions &opt) {
    Progress progress(!opt.quiet);
    try {
        const Scenario s = load_scenario(opt.scenario, opt.sets);
        if (fs::exists(opt.out_file) && !opt.overwrite)
            throw ScenarioError(opt.out_file + ": the file exists; give --overwrite to replace it");
        std::vector<std::string> warnings;
        const Assembly a = make_assembly(
            s,
            [&](double t, double v) {
                progress.show("settling: t = " + fixed(t, 2) + " s, largest speed " + fixed(v, 4) +
                              " m/s");
            },
            opt.force, &warnings);
        progress.done();
        for (const auto &warn : warnings)
            std::cerr << "mdem: warning: " << warn << "\n";
        double top = 0.0;
        for (std::size_t i = 0; i < a.size(); ++i)
            top = std::max(top, a.z[i] + a.r[i]);
        write_file_atomic(opt.out_file, "# mdem " + std::string(mdem::version) + " packing of " +
                                            s.path + "\n" + assembly_to_csv(a));
        if (!opt.quiet)
            std::cout << "mdem: " << a.size() << " disks, top at " << fixed(top, 3) << " m, in "
                      << opt.out_file << "\n";
    } catch (const IoError &e) {
        progress.done();
        std::cerr << "mdem: error: " << e.what() << "\n";
        return 1;
    } catch (const std::exception &e) {
        progress.done();
        return report_error(e);
    }
    return 0;
}

} // namespace mdem::app
