#include "run/simulation_impl.hpp"

#include "analysis/blocks.hpp"
#include "analysis/deposit.hpp"
#include "analysis/site_response.hpp"
#include "run/run_directory.hpp"

#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/fnv1a.hpp"
#include "io/number_text.hpp"
#include "mdem/version.hpp"
#include "run/stabilise.hpp"
#include "scenario/scenario_loader.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace fs = std::filesystem;

namespace mdem {

namespace {

std::uint64_t steps_between(double every, double dt) {
    if (every <= 0.0)
        return 0;
    return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(every / dt)));
}

// The run's own records in a checkpoint, field by field (the structs have padding).
void put_cracks(ByteWriter &w, const std::vector<CrackEvent> &cracks) {
    w.put<std::uint64_t>(cracks.size());
    for (const CrackEvent &c : cracks) {
        for (const double v : {c.time, c.x, c.z, c.nx, c.nz, c.strain})
            w.put(v);
        w.put(c.id_i);
        w.put(c.id_j);
        w.put(static_cast<std::uint8_t>(c.mode));
    }
}
std::vector<CrackEvent> get_cracks(ByteReader &r) {
    std::vector<CrackEvent> out(r.get_count(6 * 8 + 2 * 8 + 1));
    for (CrackEvent &c : out) {
        for (double *v : {&c.time, &c.x, &c.z, &c.nx, &c.nz, &c.strain})
            *v = r.get<double>();
        c.id_i = r.get<std::int64_t>();
        c.id_j = r.get<std::int64_t>();
        const auto m = r.get<std::uint8_t>();
        if (m < 1 || m > 3)
            r.fail("a crack of unknown branch " + std::to_string(m));
        c.mode = static_cast<BreakMode>(m);
    }
    return out;
}
void put_samples(ByteWriter &w, const std::vector<ProbeSample> &samples) {
    w.put<std::uint64_t>(samples.size());
    for (const ProbeSample &s : samples) {
        for (const double v : {s.time, s.x, s.z, s.vx, s.vz, s.ax, s.az})
            w.put(v);
        w.put<std::int64_t>(s.probe);
        w.put(s.id);
    }
}
std::vector<ProbeSample> get_samples(ByteReader &r) {
    std::vector<ProbeSample> out(r.get_count(7 * 8 + 2 * 8));
    for (ProbeSample &s : out) {
        for (double *v : {&s.time, &s.x, &s.z, &s.vx, &s.vz, &s.ax, &s.az})
            *v = r.get<double>();
        s.probe = static_cast<int>(r.get<std::int64_t>());
        s.id = r.get<std::int64_t>();
    }
    return out;
}

// The time-series rows: the doubles, then the counts, of each.
void put_rows(ByteWriter &w, const std::vector<TimeSeriesRow> &rows) {
    w.put<std::uint64_t>(rows.size());
    for (const TimeSeriesRow &r : rows) {
        for (const double v : {r.time, r.kinetic_energy, r.max_speed, r.runout,
                               r.largest_block_fraction, r.displaced_fraction})
            w.put(v);
        for (const std::size_t v :
             {r.contacts, r.lost, r.bonds_intact, r.cracks_tension, r.cracks_shear, r.blocks,
              r.cracks_shear_stretched, r.cracks_shear_compressed, r.cracks_opened_stretched})
            w.put<std::uint64_t>(v);
    }
}
std::vector<TimeSeriesRow> get_rows(ByteReader &r) {
    std::vector<TimeSeriesRow> out(r.get_count(6 * 8 + 9 * 8));
    for (TimeSeriesRow &row : out) {
        for (double *v : {&row.time, &row.kinetic_energy, &row.max_speed, &row.runout,
                          &row.largest_block_fraction, &row.displaced_fraction})
            *v = r.get<double>();
        for (std::size_t *v : {&row.contacts, &row.lost, &row.bonds_intact, &row.cracks_tension,
                               &row.cracks_shear, &row.blocks, &row.cracks_shear_stretched,
                               &row.cracks_shear_compressed, &row.cracks_opened_stretched})
            *v = static_cast<std::size_t>(r.get<std::uint64_t>());
    }
    return out;
}

// The figures a time-series row and the summary both give, into either (TimeSeriesRow and
// Summary name them alike).
template <class Figures>
void fill_shared_figures(const Scenario &s, const World &w, const BlockStats &st, Figures &f) {
    const auto &bn = w.bonds();
    f.kinetic_energy = w.kinetic_energy();
    f.contacts = w.contact_count();
    f.runout = runout(w.particles, floor_level(s));
    f.lost = w.lost_count();
    f.bonds_intact = bn.bonds().size();
    f.cracks_tension = bn.tension_breaks();
    f.cracks_shear = bn.shear_breaks();
    f.cracks_shear_stretched = bn.shear_stretched_breaks();
    f.cracks_shear_compressed = bn.shear_compressed_breaks();
    f.cracks_opened_stretched = bn.tension_breaks() + bn.shear_stretched_breaks();
    f.blocks = bn.formed() ? st.blocks : 0;
    f.largest_block_fraction = bn.formed() ? st.largest_fraction : 0.0;
    f.displaced_fraction = displaced_fraction(w.particles, s.output.displaced_threshold);
}

// FNV-1a of the base's records, bit for bit (samples, interval, start; horizontal, then
// vertical): a checkpoint keeps it, and a resumed run refuses to go on with another record.
std::uint64_t record_fingerprint(const BaseMotion &m) {
    Fnv1a f;
    const auto add = [&f](const double &x) {
        f.add(std::string_view(reinterpret_cast<const char *>(&x), sizeof x));
    };
    for (const RecordMotion *r : {m.record.get(), m.vertical.get()}) {
        if (!r) {
            f.add("none");
            continue;
        }
        add(r->interval());
        add(r->start());
        f.add(std::string_view(reinterpret_cast<const char *>(r->samples().data()),
                               r->samples().size() * sizeof(double)));
    }
    return f.value();
}

BuildProgress stage_progress(const SimulationOptions &opt, std::string_view name) {
    return [&opt, name](double t, double v) {
        if (opt.progress)
            opt.progress(name, t, v);
    };
}

} // namespace

Simulation::Impl::Impl() = default;
Simulation::Impl::~Impl() = default;

void Simulation::Impl::sync() {
    if (piece)
        piece->gather(*world, cracks);
}

Simulation::Simulation(Scenario s, const SimulationOptions &opt) : impl_(std::make_unique<Impl>()) {
    impl_->s = std::move(s);
    std::vector<std::string> packing_warnings;
    const Assembly assembly = make_assembly(impl_->s, stage_progress(opt, "settling the packing"),
                                            opt.force, &packing_warnings);
    start(assembly, opt);
    auto &warnings = impl_->warnings;
    warnings.insert(warnings.begin(), packing_warnings.begin(), packing_warnings.end());
}

Simulation::Simulation(Scenario s, const Assembly &assembly, const SimulationOptions &opt)
    : impl_(std::make_unique<Impl>()) {
    impl_->s = std::move(s);
    start(assembly, opt);
}

Simulation::Simulation(Simulation &&) noexcept = default;
Simulation &Simulation::operator=(Simulation &&) noexcept = default;
Simulation::~Simulation() = default;

void Simulation::start(const Assembly &assembly, const SimulationOptions &opt) {
    Impl &m = *impl_;
    BuiltWorld built = build_world(m.s, assembly, opt.force);
    m.stability_limit = built.limit.dt;
    m.warnings = std::move(built.warnings);
    m.world.emplace(std::move(built.world));
    m.stabilised =
        stabilise(m.s, *m.world, stage_progress(opt, "stabilising"), process_transport());
    drive_base_layer(m.s, *m.world);
    m.probes = resolve_probes(m.s, *m.world);
    schedule();
    if (m.row_every)
        record_row(); // the row of t = 0
    distribute();
}

// Run by mpirun on more than one process: every process holds the whole world (built or
// restored alike) and takes its piece of it.
void Simulation::distribute() {
    Impl &m = *impl_;
    Transport *t = process_transport();
    if (!t)
        return;
    m.piece = std::make_unique<Piece>(*m.world, *t);
    if (!m.root()) { // the whole state lives on rank 0 alone (its records and outputs too)
        m.world.emplace(world_def(m.s));
        m.world->take_clock(m.piece->world());
    }
}

Simulation::Simulation(const ResumeFrom &from) : impl_(std::make_unique<Impl>()) {
    Impl &m = *impl_;
    m.resumed = true;
    m.s = load_scenario(from.scenario_toml.string());
    Checkpoint c = load_checkpoint(from.checkpoint, std::string(mdem::version));
    m.world.emplace(world_def(m.s));
    try {
        m.world->restore(std::move(c.world));
    } catch (const std::invalid_argument &e) {
        throw ScenarioError(from.checkpoint.string() + ": does not fit " +
                            from.scenario_toml.string() + ": " + e.what());
    }
    restore_state(c.extra, from.checkpoint.string());
    const auto &p = m.world->particles;
    bool probes_fit = m.probes.size() == m.s.probes.size();
    for (std::size_t n = 0; probes_fit && n < m.probes.size(); ++n)
        probes_fit = m.probes[n] < p.size() && !p.fixed[m.probes[n]] &&
                     (m.s.probes[n].id < 0 || p.id[m.probes[n]] == m.s.probes[n].id);
    if (!probes_fit)
        throw ScenarioError(from.checkpoint.string() + ": its probes do not match " +
                            from.scenario_toml.string());
    schedule();
    distribute();
}

Simulation Simulation::resume(const fs::path &scenario_toml, const fs::path &checkpoint) {
    return Simulation(ResumeFrom{scenario_toml, checkpoint});
}

void Simulation::schedule() {
    Impl &m = *impl_;
    m.frame_every = m.s.output.vtk ? steps_between(m.s.output.every, m.s.run.dt) : 0;
    m.row_every =
        m.s.output.timeseries ? steps_between(m.s.output.timeseries_every, m.s.run.dt) : 0;
}

const Scenario &Simulation::scenario() const {
    return impl_->s;
}
double Simulation::time() const {
    return impl_->world->time();
}
std::uint64_t Simulation::steps() const {
    return impl_->world->steps();
}
double Simulation::dt() const {
    return impl_->s.run.dt;
}
std::uint64_t Simulation::total_steps() const {
    return static_cast<std::uint64_t>(std::llround(impl_->s.run.duration / impl_->s.run.dt));
}
double Simulation::stability_limit() const {
    return impl_->stability_limit;
}
const StabiliseReport &Simulation::stabilised() const {
    return impl_->stabilised;
}
const std::vector<std::string> &Simulation::warnings() const {
    return impl_->warnings;
}

std::size_t Simulation::size() const {
    return impl_->world->particles.size();
}
std::span<const double> Simulation::x() const {
    return impl_->world->particles.x;
}
std::span<const double> Simulation::z() const {
    return impl_->world->particles.z;
}
std::span<const double> Simulation::vx() const {
    return impl_->world->particles.vx;
}
std::span<const double> Simulation::vz() const {
    return impl_->world->particles.vz;
}
std::span<const double> Simulation::rotation() const {
    return impl_->world->particles.theta;
}
std::span<const double> Simulation::angular_velocity() const {
    return impl_->world->particles.omega;
}
std::span<const double> Simulation::radius() const {
    return impl_->world->particles.r;
}
std::span<const std::int64_t> Simulation::ids() const {
    return impl_->world->particles.id;
}
std::span<const std::uint8_t> Simulation::fixed() const {
    return impl_->world->particles.fixed;
}
std::span<const std::uint8_t> Simulation::active() const {
    return impl_->world->particles.active;
}

std::vector<BondPair> Simulation::bonds() const {
    const auto &list = impl_->world->bonds().bonds();
    std::vector<BondPair> out;
    out.reserve(list.size());
    for (const Bond &b : list)
        out.push_back({b.i, b.j});
    return out;
}

BlockStats Simulation::blocks() const {
    const World &w = *impl_->world;
    return find_blocks(w.particles, w.bonds().bonds(),
                       static_cast<std::size_t>(impl_->s.output.block_min_size));
}

Summary Simulation::summary() const {
    const Impl &m = *impl_;
    const World &w = *m.world;
    const SurfaceFit fit = deposit_angle(w.particles, floor_level(m.s));
    Summary r;
    fill_shared_figures(m.s, w, blocks(), r);
    r.particles = w.particles.mobile_count();
    r.steps = w.steps();
    r.sim_time = w.time();
    r.wall_seconds = m.wall;
    r.particle_steps_per_second = static_cast<double>(r.particles) *
                                  static_cast<double>(m.steps_run) / std::max(m.wall, 1e-12);
    r.deposit_angle_deg = fit.angle_deg;
    r.deposit_x_from = fit.x_from;
    r.deposit_x_to = fit.x_to;
    r.deposit_columns = fit.points;
    r.deposit_height_max = fit.height_max;
    r.bonds_formed = w.bonds().formed_count();
    r.floor = name(m.s.box.floor);
    r.dt = m.s.run.dt;
    r.stability_limit_dt = m.stability_limit;
    r.stabilise = m.stabilised;
    if (const BaseMotion &base = w.def().shaking; base.active())
        r.site_response = site_response(sample_base_motion(base, m.s.run.dt, w.steps()), m.samples,
                                        w.def().shaking_input == ShakingInput::inertial);
    return r;
}

const std::vector<CrackEvent> &Simulation::cracks() const {
    return impl_->cracks;
}
std::span<const CrackEvent> Simulation::cracks_since(std::size_t mark) const {
    const auto &c = impl_->cracks;
    return std::span<const CrackEvent>(c).subspan(std::min(mark, c.size()));
}
const std::vector<ProbeSample> &Simulation::probe_samples() const {
    return impl_->samples;
}
const std::vector<TimeSeriesRow> &Simulation::timeseries() const {
    return impl_->rows;
}
const std::vector<std::size_t> &Simulation::probes() const {
    return impl_->probes;
}
std::uint64_t Simulation::frame_every() const {
    return impl_->frame_every;
}
std::uint64_t Simulation::row_every() const {
    return impl_->row_every;
}

void Simulation::add_observer(Observer &o) {
    Impl &m = *impl_;
    if (m.resumed) {
        // The observer takes back the state it saved, in the order added (one added anew
        // to a resumed run has none, and sees the run from here on).
        if (const std::size_t k = m.observers.size(); k < m.pending_states.size())
            o.restore_state(m.pending_states[k]);
    } else {
        o.start(*this);
    }
    m.observers.push_back(&o);
}

void Simulation::write_run(const fs::path &dir, bool overwrite) {
    Impl &m = *impl_;
    if (!m.root())
        return; // cut among processes, rank 0 writes the run directory
    prepare_run_directory(dir, overwrite);
    write_file_atomic(dir / "scenario.toml", resolved_scenario_text(m.s));
    auto owned = std::make_unique<RunDirectory>(dir);
    RunDirectory &d = *owned;
    d.start(*this);
    m.observers.push_back(&d);
    m.run_dirs.push_back(std::move(owned));
    checkpoint(dir / "checkpoint.bin");
    // As the command line leaves a run stopped here: the tables; or, at its end, everything.
    if (steps() >= total_steps())
        d.finish(*this);
    else
        d.interrupted(*this);
}

void Simulation::record_probes() {
    Impl &m = *impl_;
    if (!m.root())
        return;
    const World &w = *m.world;
    const std::uint64_t k = w.steps();
    const auto &p = w.particles;
    for (std::size_t n = 0; n < m.probes.size(); ++n) {
        if (k % static_cast<std::uint64_t>(m.s.probes[n].every) != 0)
            continue;
        const std::size_t i = m.probes[n];
        // Position and velocity at the end of the step just taken; the acceleration of
        // eq. 13 that took the disk through it (the forces at its start, gravity, and the
        // inertial input's -a(t)). A disk driven by the base is where the base puts it.
        ProbeSample smp{
            w.time(), static_cast<int>(n + 1), p.id[i], p.x[i], p.z[i], p.vx[i], p.vz[i], 0.0, 0.0};
        if (p.driven[i]) {
            const BaseMotion &base = w.def().shaking;
            smp.x = p.x0[i] + base.displacement(w.time());
            smp.vx = base.velocity(w.time());
            smp.ax = w.base_acceleration();
        } else {
            const bool inertial = w.def().shaking_input == ShakingInput::inertial;
            smp.ax = p.fx[i] * p.inv_m[i] + w.def().gx - (inertial ? w.base_acceleration() : 0.0);
            smp.az = p.fz[i] * p.inv_m[i] + w.def().gz;
        }
        m.samples.push_back(smp);
    }
}

void Simulation::record_row() {
    Impl &m = *impl_;
    if (!m.root())
        return;
    const World &w = *m.world;
    TimeSeriesRow r;
    fill_shared_figures(m.s, w, blocks(), r);
    r.time = w.time();
    r.max_speed = w.max_speed();
    m.rows.push_back(r);
}

void Simulation::one_step() {
    Impl &m = *impl_;
    World &w = *m.world;
    if (m.piece) {
        m.piece->step();
        // The probes' disks gathered at the steps a probe records (record_probes).
        const std::uint64_t at = m.piece->world().steps();
        const bool probed = std::any_of(m.s.probes.begin(), m.s.probes.end(), [&](const auto &p) {
            return at % static_cast<std::uint64_t>(p.every) == 0;
        });
        if (probed)
            m.piece->gather_disks(m.probes, w);
        else
            w.take_clock(m.piece->world());
    } else {
        w.step();
        m.cracks.insert(m.cracks.end(), w.step_events().begin(), w.step_events().end());
    }
    record_probes();
    const std::uint64_t k = w.steps();
    const bool frame = m.frame_every && k % m.frame_every == 0;
    const bool row = m.row_every && k % m.row_every == 0;
    if (frame || row)
        m.sync();
    if (row)
        record_row();
    if (frame || row)
        for (Observer *o : m.observers)
            o->output(*this, frame, row);
}

bool Simulation::check_blowup() {
    Impl &m = *impl_;
    const World &w = *m.world;
    if (m.piece) {
        if (!m.piece->any_blowup())
            return false;
        m.sync(); // the whole state, on rank 0, where the report is made
        if (!m.root()) {
            m.blowup = BlowupReport{w.steps(), w.time(), 0, "blown up", "on another rank"};
            return true;
        }
    }
    const auto b = w.find_blowup();
    if (!b)
        return false;
    const double dt = m.s.run.dt;
    const double limit = m.stability_limit;
    BlowupReport r;
    r.step = w.steps();
    r.time = w.time();
    r.disk_id = w.particles.id[b->disk];
    r.what = b->what;
    r.cause = dt > limit
                  ? "run.dt " + fixed_decimals(dt * 1e3, 4) + " ms is above the stability limit " +
                        fixed_decimals(limit * 1e3, 4) + " ms (forced): reduce run.dt"
                  : "run.dt " + fixed_decimals(dt * 1e3, 4) + " ms against a stability limit of " +
                        fixed_decimals(limit * 1e3, 4) +
                        " ms at the start: more contacts per disk than then, or an overlap too "
                        "deep (disks placed inside each other); reduce run.dt or check the "
                        "packing";
    m.blowup = std::move(r);
    return true;
}

std::string BlowupReport::text() const {
    return "the run blew up at step " + std::to_string(step) + " (t = " + fixed_decimals(time, 4) +
           " s): disk " + std::to_string(disk_id) + " has " + what + ". Likely cause: " + cause;
}

const std::optional<BlowupReport> &Simulation::blowup() const {
    return impl_->blowup;
}
double Simulation::wall_seconds() const {
    return impl_->wall;
}
std::uint64_t Simulation::steps_run() const {
    return impl_->steps_run;
}
void Simulation::request_stop() {
    impl_->stop.store(true, std::memory_order_relaxed);
}
bool Simulation::stop_requested() const {
    return impl_->stop.load(std::memory_order_relaxed);
}

// The checkpoint of `control` if it names one, and that of each run directory of write_run.
void Simulation::write_checkpoints(const RunControl *control) const {
    impl_->sync();
    if (!impl_->root())
        return;
    if (control && !control->checkpoint.empty())
        checkpoint(control->checkpoint);
    for (const auto &d : impl_->run_dirs)
        checkpoint(d->dir() / "checkpoint.bin");
}

// The end of the run: the checkpoints first, since the observers write summary.json last,
// whose presence says the run finished (docs/guarantees.md).
void Simulation::reached_end(const RunControl *control) {
    write_checkpoints(control);
    for (Observer *o : impl_->observers)
        o->finish(*this);
}

RunEnd Simulation::advance(std::uint64_t target, const RunControl *control) {
    Impl &m = *impl_;
    const std::uint64_t total = total_steps();
    const std::uint64_t ckpt_every = steps_between(m.s.output.checkpoint_every, m.s.run.dt);
    const std::uint64_t first = m.world->steps() + 1;
    using clock = std::chrono::steady_clock;
    const auto seconds_since = [](clock::time_point t) {
        return std::chrono::duration<double>(clock::now() - t).count();
    };
    const clock::time_point start = clock::now();
    // The stepping's wall time and steps, counted into wall_seconds() and steps_run() when
    // it returns and before the run's end writes its summary (the end's own writing not).
    clock::time_point counted_from = start;
    std::uint64_t uncounted_from = first;
    const auto count = [&] {
        m.wall += seconds_since(counted_from);
        m.steps_run += m.world->steps() + 1 - uncounted_from;
        uncounted_from = m.world->steps() + 1;
    };
    // The frames of write_run's directories are written when a stepping call returns (their
    // failure thrown then), or when it throws (that error is the one reported).
    struct FramesFinished {
        const std::vector<std::unique_ptr<RunDirectory>> &dirs;
        ~FramesFinished() {
            for (const auto &d : dirs)
                try {
                    d->finish_frames();
                } catch (...) { // NOLINT(bugprone-empty-catch): another error is on its way
                }
        }
    } frames_finished{m.run_dirs};
    const auto returned = [&](RunEnd why) {
        count();
        for (const auto &d : m.run_dirs)
            d->finish_frames();
        return why;
    };
    for (std::uint64_t k = first; k <= target; ++k) {
        one_step();
        if ((k % 16 == 0 || k == total) && check_blowup())
            return returned(RunEnd::blew_up);
        if (k == total) {
            count();
            reached_end(control); // the loop ends here, unless asked for steps past the end
            counted_from = clock::now();
            continue;
        }
        if (ckpt_every && k % ckpt_every == 0)
            write_checkpoints(control);
        // Cut among processes, every process stops at the same step (asked every 16 steps).
        if (!m.piece ? m.stop.exchange(false, std::memory_order_relaxed)
                     : k % 16 == 0 && m.piece->transport().any(
                                          m.stop.exchange(false, std::memory_order_relaxed)))
            return returned(RunEnd::stop_requested);
        if (control && k == control->stop_at_step)
            return returned(RunEnd::stop_at);
        if (control && (k & 255U) == 0 && control->progress)
            control->progress(*this, static_cast<double>(k - first + 1) /
                                         std::max(seconds_since(start), 1e-9));
    }
    return returned(RunEnd::finished);
}

RunEnd Simulation::step(std::uint64_t n) {
    return advance(steps() + n, nullptr);
}

RunEnd Simulation::run_until(double t) {
    const double k = std::round(t / impl_->s.run.dt);
    return k <= static_cast<double>(steps()) ? RunEnd::finished
                                             : advance(static_cast<std::uint64_t>(k), nullptr);
}

RunEnd Simulation::run(const RunControl &control) {
    const RunEnd why = advance(total_steps(), &control);
    if (why != RunEnd::finished) {
        if (why != RunEnd::blew_up)
            write_checkpoints(&control);
        for (Observer *o : impl_->observers)
            o->interrupted(*this);
    }
    return why;
}

std::string Simulation::save_state() const {
    const Impl &m = *impl_;
    std::string out;
    StringSink sink(out);
    ByteWriter w(sink);
    w.put_vector(m.probes);
    put_cracks(w, m.cracks);
    put_samples(w, m.samples);
    put_rows(w, m.rows);
    w.put(m.stability_limit);
    w.put(record_fingerprint(m.world->def().shaking));
    const StabiliseReport &st = m.stabilised;
    w.put<std::uint8_t>(st.ran ? 1 : 0);
    w.put(st.duration);
    w.put<std::uint8_t>(st.at_rest ? 1 : 0);
    w.put(st.end_speed);
    w.put<std::uint64_t>(st.bonds_start);
    w.put<std::uint64_t>(st.bonds_end);
    w.put(st.displaced_fraction);
    w.put<std::uint64_t>(m.observers.size());
    for (const Observer *o : m.observers)
        w.put_string(o->save_state());
    return out;
}

void Simulation::restore_state(const std::string &bytes, const std::string &source) {
    Impl &m = *impl_;
    ByteReader r(bytes, source);
    m.probes = r.get_vector<std::size_t>();
    m.cracks = get_cracks(r);
    m.samples = get_samples(r);
    m.rows = get_rows(r);
    m.stability_limit = r.get<double>();
    if (r.get<std::uint64_t>() != record_fingerprint(m.world->def().shaking))
        throw ScenarioError(source + ": the run was shaken by another record than " + m.s.path +
                            " gives now (its shaking.record, or the record file, or "
                            "how it is windowed, corrected or scaled, has changed)");
    StabiliseReport &st = m.stabilised;
    st.ran = r.get<std::uint8_t>() != 0;
    st.duration = r.get<double>();
    st.at_rest = r.get<std::uint8_t>() != 0;
    st.end_speed = r.get<double>();
    st.bonds_start = static_cast<std::size_t>(r.get<std::uint64_t>());
    st.bonds_end = static_cast<std::size_t>(r.get<std::uint64_t>());
    st.displaced_fraction = r.get<double>();
    m.pending_states.resize(r.get_count(8));
    for (std::string &s : m.pending_states)
        s = r.get_string();
    if (!r.at_end())
        r.fail("run data after the end");
}

void Simulation::checkpoint(const fs::path &path) const {
    save_checkpoint(path, impl_->world->state(), save_state(), std::string(mdem::version));
}

} // namespace mdem
