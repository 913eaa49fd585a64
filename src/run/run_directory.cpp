#include "run/run_directory.hpp"

#include "run/simulation_impl.hpp"

#include "analysis/deposit.hpp"
#include "analysis/site_response.hpp"
#include "io/assembly_csv.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/network_vtk.hpp"
#include "io/number_text.hpp"
#include "io/vtk_writer.hpp"
#include "mdem/version.hpp"
#include "parallel/transport.hpp"
#include "render/frame.hpp"
#include "scenario/resources.hpp"
#include "scenario/scenario_loader.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace fs = std::filesystem;

namespace mdem {

namespace {

// The encoding of the frames that output.compression and output.precision ask for.
VtpEncoding frame_encoding(const OutputSpec &o) {
    return {.zlib = o.compression == OutputSpec::Compression::zlib,
            .float32 = o.precision == OutputSpec::Precision::float32};
}

// Streams a VTK piece to its file.
void write_piece(const fs::path &path, const VtpPiece &piece, const VtpEncoding &encoding) {
    AtomicFileWriter out(path);
    write_vtp(out, piece, encoding);
    out.commit();
}

std::string frame_name(const char *stem, std::size_t k, const char *extension = "vtp") {
    char name[64];
    std::snprintf(name, sizeof name, "snapshots/%s_%06zu.%s", stem, k, extension);
    return name;
}

// The renderer's view for a view of output.render.
View render_view(OutputSpec::View v) {
    switch (v) {
    case OutputSpec::View::displacement:
        return View::displacement;
    case OutputSpec::View::bonds:
        return View::bonds;
    case OutputSpec::View::cracks:
        return View::cracks;
    case OutputSpec::View::speed:
        break;
    }
    return View::speed;
}

// Available memory (MemAvailable of /proc/meminfo), bytes; 0 when unknown.
double available_memory() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    double kb = 0.0;
    std::string unit;
    while (in >> key >> kb >> unit)
        if (key == "MemAvailable:")
            return kb * 1024.0;
    return 0.0;
}

// The first line of every scenario.toml a run writes: what marks a run directory as mdem's.
constexpr std::string_view resolved_header = "# Resolved scenario of this run";

bool is_temporary(const std::string &name) { // AtomicFileWriter's .<name>.tmp.<pid>
    return name.size() > 1 && name[0] == '.' && name.find(".tmp.") != std::string::npos;
}

bool ends_with(const std::string &s, std::string_view tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Whether `entry`, `depth` levels below the top of a run directory, is one mdem writes
// there: the run's files at the top, VTK frames in snapshots/, pictures and videos in
// figures/ (mdem render's default), and the temporary files of an interrupted write.
bool written_by_mdem(const fs::directory_entry &entry, int depth) {
    const std::string name = entry.path().filename().string();
    if (entry.is_symlink())
        return false;
    if (depth == 0) {
        if (entry.is_directory())
            return name == "snapshots" || name == "figures";
        static constexpr std::string_view files[] = {
            "scenario.toml", "summary.json", "timeseries.csv", "cracks.csv",
            "probes.csv",    "final.csv",    "checkpoint.bin", "particles.pvd",
            "bonds.pvd",     "cracks.pvd",   "blowup.vtp",     "base.csv"};
        return entry.is_regular_file() &&
               (is_temporary(name) ||
                std::find(std::begin(files), std::end(files), name) != std::end(files));
    }
    if (depth != 1 || !entry.is_regular_file())
        return false;
    const std::string in = entry.path().parent_path().filename().string();
    if (in == "snapshots")
        return ends_with(name, ".vtp") || ends_with(name, ".vtm") || is_temporary(name);
    return ends_with(name, ".png") || ends_with(name, ".mp4") || is_temporary(name); // figures
}

// Why `dir` is not an mdem run directory, or "" when it is one: its scenario.toml was written
// by a run (its first line is resolved_header), and every entry in it is one that mdem
// writes (written_by_mdem). Only such a directory is replaced by --overwrite, so a file of
// the user's, or a directory that only holds a scenario, is never deleted.
std::string not_a_run_directory(const fs::path &dir) {
    std::ifstream in(dir / "scenario.toml");
    std::string first;
    if (!in || !std::getline(in, first) || first.rfind(resolved_header, 0) != 0)
        return "it has no scenario.toml written by mdem run";
    std::vector<fs::path> foreign;
    for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
         ++it) {
        if (written_by_mdem(*it, it.depth()))
            continue;
        foreign.push_back(it->path());
        if (it->is_directory())
            it.disable_recursion_pending();
    }
    if (foreign.empty())
        return "";
    std::sort(foreign.begin(), foreign.end());
    return foreign.front().string() + " is not a file mdem writes" +
           (foreign.size() > 1 ? " (nor are " + std::to_string(foreign.size() - 1) + " more)"
                               : std::string());
}

void put_frames(ByteWriter &w, const std::vector<std::pair<double, std::string>> &frames) {
    w.put<std::uint64_t>(frames.size());
    for (const auto &[t, name] : frames) {
        w.put(t);
        w.put_string(name);
    }
}
std::vector<std::pair<double, std::string>> get_frames(ByteReader &r) {
    std::vector<std::pair<double, std::string>> frames(r.get_count(8 + 8));
    for (auto &[t, name] : frames) {
        t = r.get<double>();
        name = r.get_string();
    }
    return frames;
}

} // namespace

void check_run_directory(const fs::path &dir, bool overwrite) {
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
    if (const std::string why = not_a_run_directory(dir); !why.empty())
        throw ScenarioError(dir.string() +
                            ": --overwrite refused: not an mdem run directory, which holds only "
                            "the files of a run: " +
                            why + "; move it away or choose another directory with -o");
}

void prepare_run_directory(const fs::path &dir, bool overwrite) {
    check_run_directory(dir, overwrite);
    if (fs::exists(dir) && !fs::is_empty(dir))
        fs::remove_all(dir);
    fs::create_directories(dir / "snapshots");
}

std::string resolved_scenario_text(const Scenario &s) {
    return std::string(resolved_header) + ": every key, defaults filled in.\n# mdem " +
           std::string(mdem::version) + " (" + mdem::git_hash + "), from " + s.path + "\n" +
           scenario_to_toml(s);
}

void check_resources(const Scenario &s, const fs::path &dir) {
    const ResourceEstimate e = estimate_resources(s);
    const auto gb = [](double b) { return fixed_decimals(b / 1e9, 2) + " GB"; };
    const double mem = available_memory();
    // Run by mpirun, each process of this machine holds the whole world while the run is set
    // up (parallel/piece.hpp), and then its piece of it beside (rank 0 the whole world).
    const int ranks = ProcessGroup::size(), here = ProcessGroup::node_size();
    const double need = e.memory_bytes * here * (1.0 + (ranks > 1 ? 1.0 / ranks : 0.0));
    if (mem > 0.0 && need > 0.9 * mem)
        throw ScenarioError(s.path + ": packing: about " + fixed_decimals(e.disks, 0) +
                            " disks would need about " + gb(need) + " of memory" +
                            (here > 1 ? " (" + std::to_string(here) +
                                            " processes here, each holding the whole world "
                                            "while the run is set up)"
                                      : "") +
                            "; this machine has " + gb(mem) + " available");
    fs::path probe = fs::absolute(dir);
    while (!probe.empty() && !fs::exists(probe))
        probe = probe.parent_path();
    std::error_code ec;
    const auto space = fs::space(probe, ec);
    if (!ec && e.output_bytes > static_cast<double>(space.available))
        throw ScenarioError(s.path + ": output: the run would write about " + gb(e.output_bytes) +
                            " (" + fixed_decimals(e.disks, 0) + " disks, output.every " +
                            fixed_decimals(s.output.every, 3) + " s over " +
                            fixed_decimals(s.run.duration, 2) + " s); " + probe.string() + " has " +
                            gb(static_cast<double>(space.available)) +
                            " free: write fewer snapshots (a larger output.every) or elsewhere");
}

RenderScene scene_from(const Scenario &s, const std::string &name) {
    RenderScene scene;
    scene.case_name = name;
    scene.box_width = s.packing.width;
    scene.floor_length = s.box.floor_length;
    scene.floor_level = 0.0; // the bottom wall; a rough floor's grains are disks in the frames
    scene.floor = s.box.bottom;
    scene.left_wall = s.box.left;
    scene.right_wall = s.box.right;
    if (s.box.remove == BoxSpec::Remove::left)
        scene.left_removed_at = s.box.remove_at;
    else if (s.box.remove == BoxSpec::Remove::right)
        scene.right_removed_at = s.box.remove_at;
    return scene;
}

RunDirectory::RunDirectory(fs::path dir) : dir_(std::move(dir)) {}

void RunDirectory::start(const Simulation &sim) {
    const World &w = world_of(sim);
    // The pictures' extent: the box and the floor beyond it, up to above the initial top;
    // their speed scale: the speed of a free fall from that top, sqrt(2 g H).
    double top = 0.0;
    for (std::size_t i = 0; i < w.particles.size(); ++i)
        top = std::max(top, w.particles.z[i] + w.particles.r[i]);
    render_zmax_ = top + 0.5;
    render_speed_max_ = nice_ceil(std::sqrt(2.0 * sim.scenario().run.gravity * std::max(top, 0.1)));
    output(sim, sim.frame_every() != 0, sim.row_every() != 0);
}

void RunDirectory::output(const Simulation &sim, bool frame, bool /*row*/) {
    writer_.check(); // a frame that failed stops the run at the next output time
    if (frame)
        hand_frame(sim); // the rows are the Simulation's, written with the tables
}

void RunDirectory::hand_frame(const Simulation &sim) {
    writer_.wait(); // one frame in flight at most: the one before is written (backpressure)
    scenario_ = sim.scenario();
    capture_frame_state(world_of(sim), sim.cracks_since(cracks_handed_), state_);
    cracks_handed_ = sim.crack_count();
    writer_.submit([this] { write_frame(); });
}

void RunDirectory::finish_frames() const {
    writer_.wait();
}

void RunDirectory::write_pictures(const RenderFrame &frame) const {
    const Scenario &s = scenario_;
    fs::create_directories(dir_ / "figures");
    const RenderScene scene = scene_from(s, s.name);
    RenderOptions opt;
    opt.extent = {-0.5, s.packing.width + s.box.floor_length + 0.5, -0.3, render_zmax_};
    if (!s.output.render_window.empty()) {
        const std::array<double, 4> win = parse_window(s.output.render_window);
        opt.extent = {win[0], win[1], win[2], win[3]};
        opt.window = true;
    }
    opt.speed_max = render_speed_max_;
    opt.threshold = s.output.displaced_threshold;
    for (const OutputSpec::View v : s.output.render) {
        const View view = render_view(v);
        char name[96];
        std::snprintf(name, sizeof name, "figures/%s_t%.2f.png",
                      std::string(view_name(view)).c_str(), frame.time);
        render_view(frame, view, scene, opt, dir_ / name);
    }
}

// On the writer's thread, from state_: the pictures, then each frame and its collection, in
// the order a frame was always written (a failure leaves the lists as it left them).
void RunDirectory::write_frame() {
    const Scenario &s = scenario_;
    FrameState &f = state_;
    const double t = f.time;
    cracks_.insert(cracks_.end(), f.new_cracks.begin(), f.new_cracks.end());
    BondNetwork network; // from a copy, so that state_ keeps its buffer for the next frame
    network.restore(f.bonds, f.law, 0, {}, {}, f.pair_laws, f.materials);
    const std::vector<Bond> &bonds = network.bonds();
    if (!s.output.render.empty())
        write_pictures(frame_from_disks(f.disks, bonds, f.has_bonds, t, cracks_));
    const std::size_t k = particle_frames_.size();
    const VtpEncoding encoding = frame_encoding(s.output);
    {
        BlockStats st;
        std::vector<DiskValues> extra;
        if (f.bonds_formed) {
            st = find_blocks(f.disks, bonds, static_cast<std::size_t>(s.output.block_min_size));
            extra.emplace_back("block", st.block_of);
        }
        write_piece(dir_ / frame_name("particles", k), particles_piece(f.disks, t, extra),
                    encoding);
    }
    particle_frames_.emplace_back(t, frame_name("particles", k));
    write_file_atomic(dir_ / "particles.pvd", pvd_collection(particle_frames_));
    if (s.bonds.enabled) {
        write_piece(dir_ / frame_name("bonds", k), bonds_piece(f.disks, network, t), encoding);
        bond_frames_.emplace_back(t, frame_name("bonds", k));
        write_file_atomic(dir_ / "bonds.pvd", pvd_collection(bond_frames_));
        // Each crack once, in the frame of the interval it opened in; the multiblock of the
        // time step lists the frames so far, their union the crack map.
        const auto opened = std::span<const CrackEvent>(cracks_).subspan(cracks_written_);
        write_piece(dir_ / frame_name("cracks", k), cracks_piece(opened, t), encoding);
        cracks_written_ = cracks_.size();
        std::vector<std::string> parts;
        for (std::size_t j = 0; j <= k; ++j)
            parts.push_back(fs::path(frame_name("cracks", j)).filename().string());
        write_file_atomic(dir_ / frame_name("cracks", k, "vtm"), vtm_collection(parts));
        crack_frames_.emplace_back(t, frame_name("cracks", k, "vtm"));
        write_file_atomic(dir_ / "cracks.pvd", pvd_collection(crack_frames_));
    }
}

void RunDirectory::write_tables(const Simulation &sim) const {
    const Scenario &s = sim.scenario();
    if (sim.row_every()) {
        std::string csv = std::string(timeseries_header) + "\n";
        for (const TimeSeriesRow &r : sim.timeseries())
            csv += timeseries_line(r);
        write_file_atomic(dir_ / "timeseries.csv", csv);
    }
    if (s.bonds.enabled)
        write_file_atomic(dir_ / "cracks.csv", cracks_csv(sim.cracks()));
    if (!s.probes.empty()) {
        std::string csv = std::string(probes_header) + "\n";
        for (const ProbeSample &smp : sim.probe_samples())
            csv += probe_line(smp);
        write_file_atomic(dir_ / "probes.csv", csv);
    }
    if (const BaseMotion &base = world_of(sim).def().shaking; base.active())
        write_file_atomic(dir_ / "base.csv",
                          base_csv(sample_base_motion(base, s.run.dt, sim.steps())));
}

void RunDirectory::finish(const Simulation &sim) {
    writer_.wait(); // the frames first: a failed one is the run's error, and no summary
    write_tables(sim);
    if (sim.scenario().output.final_csv) {
        AtomicFileWriter out(dir_ / "final.csv");
        write_assembly_csv(out, world_of(sim).particles);
        out.commit();
    }
    write_summary(sim);
}

void RunDirectory::interrupted(const Simulation &sim) {
    writer_.wait();
    write_tables(sim);
    if (sim.blowup())
        write_piece(dir_ / "blowup.vtp", particles_piece(world_of(sim).particles, sim.time()),
                    frame_encoding(sim.scenario().output));
}

std::string summary_json(const Summary &f) {
    nlohmann::ordered_json j;
    j["particles"] = f.particles;
    j["steps"] = f.steps;
    j["sim_time"] = f.sim_time;
    j["wall_seconds"] = f.wall_seconds;
    j["particle_steps_per_second"] = f.particle_steps_per_second;
    j["kinetic_energy"] = f.kinetic_energy;
    j["runout"] = f.runout;
    j["deposit_angle_deg"] = f.deposit_angle_deg;
    j["deposit_fit"] = {{"x_from", f.deposit_x_from},
                        {"x_to", f.deposit_x_to},
                        {"columns", f.deposit_columns},
                        {"height_max", f.deposit_height_max}};
    j["bonds_formed"] = f.bonds_formed;
    j["bonds_intact"] = f.bonds_intact;
    j["cracks_tension"] = f.cracks_tension;
    j["cracks_shear"] = f.cracks_shear;
    j["cracks_shear_stretched"] = f.cracks_shear_stretched;
    j["cracks_shear_compressed"] = f.cracks_shear_compressed;
    j["cracks_opened_stretched"] = f.cracks_opened_stretched;
    j["blocks"] = f.blocks;
    j["largest_block_fraction"] = f.largest_block_fraction;
    j["displaced_fraction"] = f.displaced_fraction;
    j["contacts"] = f.contacts;
    j["lost"] = f.lost;
    j["floor"] = f.floor;
    j["dt"] = f.dt;
    j["stability_limit_dt"] = f.stability_limit_dt;
    if (const StabiliseReport &stage = f.stabilise; stage.ran)
        j["stabilise"] = {
            {"duration", stage.duration},   {"at_rest", stage.at_rest},
            {"end_speed", stage.end_speed}, {"bonds_start", stage.bonds_start},
            {"bonds_end", stage.bonds_end}, {"displaced_fraction", stage.displaced_fraction}};
    if (const SiteResponse &site = f.site_response; site.shaken) {
        nlohmann::ordered_json probes = nlohmann::ordered_json::array();
        for (const ProbeResponse &p : site.probes) {
            nlohmann::ordered_json e = {{"probe", p.probe},
                                        {"id", p.id},
                                        {"peak_acceleration", p.peak_acceleration},
                                        {"peak_acceleration_raw", p.peak_acceleration_raw},
                                        {"amplification", p.amplification}};
            e["peak_frequency"] = p.has_peak ? nlohmann::ordered_json(p.peak_frequency) : nullptr;
            e["peak_ratio"] = p.has_peak ? nlohmann::ordered_json(p.peak_ratio) : nullptr;
            probes.push_back(e);
        }
        j["site_response"] = {{"pga", site.pga},
                              {"pgv", site.pgv},
                              {"pgd", site.pgd},
                              {"arias_intensity", site.arias_intensity},
                              {"probes", probes}};
    }
    j["version"] = mdem::version;
    j["git_hash"] = mdem::git_hash;
    return j.dump(2) + "\n";
}

void RunDirectory::write_summary(const Simulation &sim) const {
    write_file_atomic(dir_ / "summary.json", summary_json(sim.summary()));
}

std::string RunDirectory::save_state() const {
    // The frame in flight is written first, so that the checkpoint's lists name the frames
    // the directory holds, no more and no fewer; its failure is thrown here, before any
    // checkpoint says it was written.
    writer_.wait();
    std::string out;
    StringSink sink(out);
    ByteWriter w(sink);
    put_frames(w, particle_frames_);
    put_frames(w, bond_frames_);
    put_frames(w, crack_frames_);
    w.put<std::uint64_t>(cracks_written_);
    w.put(render_zmax_);
    w.put(render_speed_max_);
    return out;
}

void RunDirectory::restore_state(const std::string &bytes) {
    writer_.wait();
    ByteReader r(bytes, (dir_ / "checkpoint.bin").string());
    particle_frames_ = get_frames(r);
    bond_frames_ = get_frames(r);
    crack_frames_ = get_frames(r);
    cracks_written_ = r.get<std::uint64_t>();
    render_zmax_ = r.get<double>();
    render_speed_max_ = r.get<double>();
    if (!r.at_end())
        r.fail("run directory data after the end");
    cracks_.clear(); // the next frame hands over every crack of the run
    cracks_handed_ = 0;
}

} // namespace mdem
