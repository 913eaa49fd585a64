// World's step (core/world.hpp): its stages in the order it runs them, the one pass of the
// threads that computes the forces and moves the disks, the walls, and the stability limit.
#include "core/world.hpp"

#include "core/simd.hpp"
#include "core/threads.hpp"
#include "core/vectors.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mdem {

namespace {

using Clock = std::chrono::steady_clock;

// Unit tangent of a contact: the normal n rotated by +90 degrees in the (x, z) plane.
// Angular velocity omega is positive counter-clockwise (x to the right, z up), so the
// velocity of a point at offset a n from a centre is omega * a * t.
struct Frame {
    double nx, nz, tx, tz;
};
inline Frame frame(double nx, double nz) {
    return {nx, nz, -nz, nx};
}

class StageTimer {
public:
    StageTimer(bool on, double &acc) : on_(on), acc_(acc) {
        if (on_)
            t0_ = Clock::now();
    }
    ~StageTimer() {
        if (on_)
            acc_ += std::chrono::duration<double>(Clock::now() - t0_).count();
    }
    StageTimer(const StageTimer &) = delete;
    StageTimer &operator=(const StageTimer &) = delete;

private:
    bool on_;
    double &acc_;
    Clock::time_point t0_;
};

} // namespace

World::World(WorldDef def) : def_(std::move(def)), nlist_(def_.skin) {
    wall_on_ = {def_.box.left, def_.box.right, def_.box.bottom};
    moves_base_ = def_.shaking.active() && def_.shaking_input != ShakingInput::inertial;
    nlist_.keep_rolling(def_.contact.rolling());
    moves_base_z_ = def_.shaking.vertical_active() && def_.shaking_input != ShakingInput::inertial;
}

void World::reset_clock() {
    time_ = 0.0;
    steps_ = 0;
    particles.mark_reference();
}

void World::initialise() {
    for (auto &s : wall_s_)
        s.assign(particles.size(), 0.0);
    for (auto &m : wall_m_)
        m.assign(def_.contact.rolling() ? particles.size() : 0, 0.0);
    nlist_.rebuild(particles);
    size_pair_slots(); // before the first step, not in it
    if (def_.bonds && def_.bond_form_at <= 0.0 && !bonds_.formed())
        bonds_.form(particles, def_.bond_law, def_.materials.bond, def_.materials.count);
    initialised_ = true;
}

// The order of a step: the schedule first (walls removed, bonds formed at time t), so that
// a wall removed at t exerts no force at t; then the neighbour list, since contacts need
// current pairs; then the forces, which all read the same positions and velocities at t:
// each contact's force and each bond's force (with its break check) into their own slots,
// then one pass in which each disk sums, from a clean slate (the viscous term), its
// contacts and then its bonds (eq. 12), adds its walls' and is moved by one semi-implicit
// Euler update to t + dt.
void World::step() {
    if (!initialised_)
        throw std::logic_error("World::step called before initialise()");
    events_.clear();
    {
        StageTimer t(profiling, profile_.schedule);
        apply_schedule();
    }
    {
        StageTimer t(profiling, profile_.neighbours);
        prepare_splits();
    }
    forces_and_update(true);
    if (exchange_)
        exchange_->update_ghosts(*this);
    ++steps_;
    time_ = static_cast<double>(steps_) * def_.dt; // no accumulated rounding
    if ((steps_ & 63U) == 0)
        deactivate_fallen();
}

void World::prepare_splits() {
    const std::size_t n = particles.size();
    const int threads = parallel_worth(n) ? thread_count() : 1;
    split_pairs_.prepare(n, threads);
    split_disks_.prepare(n, threads);
}

// What one pass of the threads over the step's disks is: its threads, what it computes and
// how it is timed. The stages within a chunk are timed only for a profile, so that a step
// without one does not pay for their clock reads; the threads' passes are timed whenever
// there is more than one thread, for the splits' balance.
struct World::Pass {
    int threads = 1;
    std::size_t ranges = 1; // one a thread
    bool bonded = false, corotational = false, breakable = false;
    bool timed = false, profiled = false;
    Clock::time_point start{};
    double prepared = 0.0; // s: the pass's preparation, with a profile

    Clock::time_point now() const { return timed ? Clock::now() : Clock::time_point{}; }
    Clock::time_point stage_now() const { return profiled ? Clock::now() : Clock::time_point{}; }
};

// A thread's seconds in each stage of the pass.
struct World::PassTimes {
    double tested = 0.0; // the skin test
    double contacts = 0.0, bonds = 0.0, walls = 0.0, integrate = 0.0;
};

namespace {

double seconds_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

// A range's share of a pass was the time its thread took for the disks it did, in
// proportion to the disks of its own range (other threads may have done some of them, or it
// may have done some of theirs); 0, not known, when it did none, which keeps the split as
// it is for a step (WorkSplit::rebalance). So does a thread that runs more than one range (a
// runtime that gives fewer threads than asked for): its later ranges find their chunks
// taken.
double own_time(const WorkSplit &split, int r, double busy, std::size_t done) {
    const auto size = static_cast<double>(split.end(r) - split.begin(r));
    return done == 0 ? 0.0 : busy * size / static_cast<double>(done);
}

} // namespace

// Each thread takes a range of disks of split_pairs_ with the pairs and bonds whose first
// disk is in it, and a range of split_disks_ with its disks near the walls, in chunks
// (ChunkQueue: a thread done with its own chunks takes the untaken ones of a late thread).
// Before the barrier a thread reads any disk's state and writes the slots of the pairs and
// bonds of its chunks; after it, it reads the slots of any pair of its chunks' disks and
// writes those disks only. So no thread reads what another writes in the same half, and a
// disk's result does not depend on the ranges or the chunks. With test_skin the pass begins
// with the neighbour list's skin test, each thread for its range of split_disks_ (the disks
// it has moved, but for chunks another thread took over); if a disk has moved too far the
// pass stops there, the list is rebuilt and the pass run again without it.
void World::forces_and_update(bool test_skin) {
    const Pass pass = begin_pass(test_skin);
    PassTimes main; // the main thread's
    bool rebuild = false;
    in_threads(pass.threads, [&] {
        PassTimes own;
        if (test_skin) {
            const bool moved = skin_moved(pass, own);
            if (thread_index() == 0) {
                main.tested = own.tested;
                rebuild = moved;
            }
            if (moved)
                return; // every thread, after the same barrier
        }
        pair_stage(pass, own);
        if (pass.corotational) {
#pragma omp barrier
            corotational_bond_stage(pass, own);
        }
#pragma omp barrier
        disk_stage(pass, own);
        if (thread_index() == 0)
            main = own;
    });
    if (rebuild) {
        if (exchange_) {
            StageTimer t(profiling, profile_.neighbours);
            exchange_->redistribute(*this);
        } else {
            rebuild_neighbours(pass);
        }
        forces_and_update(false);
        return;
    }
    end_pass(pass, main);
}

// The step's lists and slots made ready for the pass: the runs of moving disks, the pairs'
// slots and masses, the walls' histories and the disks near them, the bonds' step, the
// queues of chunks. The splits were prepared for this step's disks and threads by step().
World::Pass World::begin_pass(bool test_skin) {
    const auto prep = profiling ? Clock::now() : Clock::time_point{};
    Pass pass;
    const std::size_t n = particles.size();
    pass.bonded = bonds_.formed();
    pass.corotational = pass.bonded && bonds_.law().corotational;
    pass.breakable = bonds_breakable;
    pass.threads = split_pairs_.threads();
    pass.ranges = static_cast<std::size_t>(pass.threads);
    pass.timed = pass.threads > 1 || profiling;
    pass.profiled = profiling;
    if (moving_masses_ != particles.mass_version || moving_n_ != n)
        find_moving();
    prepare_contacts();
    prepare_walls();
    if (pass.bonded)
        bonds_.begin_step(n, pass.threads);
    const std::size_t chunk = ChunkQueue::chunk_for(n, pass.threads);
    pair_queue_.reset(split_pairs_, chunk);
    if (pass.corotational)
        bond_queue_.reset(split_pairs_, chunk);
    disk_queue_.reset(split_disks_, chunk);
    pass.start = pass.timed ? Clock::now() : Clock::time_point{};
    pass.prepared = profiling ? seconds_between(prep, pass.start) : 0.0;
    if (test_skin)
        nlist_.begin_test(pass.ranges);
    return pass;
}

// The skin test of this thread's ranges of split_disks_, then a barrier: whether a disk has
// moved too far (the same answer on every thread).
bool World::skin_moved(const Pass &pass, PassTimes &own) {
    const auto t0 = pass.now();
    each_range(pass.ranges, [&](std::size_t ru) {
        const auto r = static_cast<int>(ru);
        nlist_.test(particles, split_disks_.begin(r), split_disks_.end(r), ru);
    });
    own.tested = seconds_between(t0, pass.now());
#pragma omp barrier
    if (!exchange_)
        return nlist_.moved(particles);
    // Every piece's answer, asked by the main thread alone (MPI_THREAD_FUNNELED).
    if (thread_index() == 0)
        any_moved_ = exchange_->any_moved(nlist_.moved(particles));
#pragma omp barrier
    return any_moved_;
}

// The contacts' and bonds' slots of the pairs and bonds of the disks [a, b), on the thread
// of range ru (with the corotational law the bonds' angles: their forces follow after a
// barrier).
void World::slots(const Pass &pass, PassTimes &own, std::size_t a, std::size_t b, std::size_t ru) {
    const auto t0 = pass.stage_now();
    if (refresh_masses_)
        contact_slots<true>(nlist_.first_pair_of(a), nlist_.first_pair_of(b));
    else
        contact_slots<false>(nlist_.first_pair_of(a), nlist_.first_pair_of(b));
    const auto t1 = pass.stage_now();
    if (pass.corotational)
        bonds_.angles(particles, a, b);
    else if (pass.bonded)
        bonds_.forces(particles, bonds_.first_bond_of(a), bonds_.first_bond_of(b), pass.breakable,
                      time_, static_cast<int>(ru));
    const auto t2 = pass.stage_now();
    own.contacts += seconds_between(t0, t1);
    own.bonds += seconds_between(t1, t2);
}

// Stages 3 and 4 (contacts, bonds): this thread's chunks of the pairs' queue.
void World::pair_stage(const Pass &pass, PassTimes &own) {
    each_range(pass.ranges, [&](std::size_t ru) {
        const auto r = static_cast<int>(ru);
        const auto t0 = pass.now();
        const std::size_t done =
            pair_queue_.run(ru, [&](std::size_t a, std::size_t b) { slots(pass, own, a, b, ru); });
        split_pairs_.record(r, own_time(split_pairs_, r, seconds_between(t0, pass.now()), done));
    });
}

// Stage 4 with the corotational law: the bonds' forces, once every disk's angle is known.
void World::corotational_bond_stage(const Pass &pass, PassTimes &own) {
    each_range(pass.ranges, [&](std::size_t ru) {
        const auto r = static_cast<int>(ru);
        const auto t0 = pass.now();
        const std::size_t done = bond_queue_.run(ru, [&](std::size_t a, std::size_t b) {
            const auto t1 = pass.stage_now();
            bonds_.forces(particles, bonds_.first_bond_of(a), bonds_.first_bond_of(b),
                          pass.breakable, time_, r);
            own.bonds += seconds_between(t1, pass.stage_now());
        });
        // Both passes' times, or none known if either is not.
        const double second = own_time(split_pairs_, r, seconds_between(t0, pass.now()), done);
        const double first = split_pairs_.recorded(r);
        split_pairs_.record(r, first > 0.0 && second > 0.0 ? first + second : 0.0);
    });
}

// Stages 5 to 7 (the sums, the walls, the update): this thread's chunks of the disks' queue.
void World::disk_stage(const Pass &pass, PassTimes &own) {
    const auto walls_of = [this](std::size_t i) {
        return static_cast<std::size_t>(std::lower_bound(wall_near_.begin(), wall_near_.end(), i) -
                                        wall_near_.begin());
    };
    each_range(pass.ranges, [&](std::size_t ru) {
        const auto r = static_cast<int>(ru);
        const auto t0 = pass.now();
        const std::size_t done = disk_queue_.run(ru, [&](std::size_t a, std::size_t b) {
            const auto t1 = pass.stage_now();
            if (def_.contact.rolling()) {
                if (pass.bonded)
                    sum_pair_forces<true, true>(a, b);
                else
                    sum_pair_forces<false, true>(a, b);
            } else if (pass.bonded) {
                sum_pair_forces<true, false>(a, b);
            } else {
                sum_pair_forces<false, false>(a, b);
            }
            const auto t2 = pass.stage_now();
            compute_walls(walls_of(a), walls_of(b));
            const auto t3 = pass.stage_now();
            integrate(a, b);
            const auto t4 = pass.stage_now();
            own.contacts += seconds_between(t1, t2);
            own.walls += seconds_between(t2, t3);
            own.integrate += seconds_between(t3, t4);
        });
        split_disks_.record(r, own_time(split_disks_, r, seconds_between(t0, pass.now()), done));
    });
}

// The list rebuilt after a pass stopped by the skin test; the preparation and the test were
// for the old list: the neighbour stage's time.
void World::rebuild_neighbours(const Pass &pass) {
    if (profiling)
        profile_.neighbours += pass.prepared + seconds_between(pass.start, Clock::now());
    StageTimer t(profiling, profile_.neighbours);
    find_list();
}

void World::find_list() {
    // The padded lists only where sum_pair_forces reads them (no bonds, no viscosity).
    nlist_.set_padded(!bonds_.formed() && def_.viscosity == 0.0);
    nlist_.rebuild(particles, &split_pairs_);
}

void World::rebuild_list() {
    prepare_splits(); // for the disks there are now
    find_list();
}

void World::take_clock(const World &from) {
    time_ = from.time_;
    steps_ = from.steps_;
    base_u_ = from.base_u_;
    base_v_ = from.base_v_;
    base_a_ = from.base_a_;
    base_uz_ = from.base_uz_;
    base_vz_ = from.base_vz_;
    base_az_ = from.base_az_;
    wall_on_ = from.wall_on_;
}

// After a completed pass: the main thread's times into the profile, the splits rebalanced,
// the bonds broken in it recorded.
void World::end_pass(const Pass &pass, const PassTimes &main) {
    if (profiling) {
        profile_.neighbours += main.tested;
        profile_.contacts += pass.prepared + main.contacts;
        profile_.bonds += main.bonds;
        profile_.walls += main.walls;
        profile_.integrate += main.integrate;
        // The main thread's time in the pass that was not its own work.
        const double busy = main.tested + main.contacts + main.bonds + main.walls + main.integrate;
        profile_.wait += std::max(0.0, seconds_between(pass.start, Clock::now()) - busy);
    }
    if (pass.threads > 1) {
        stolen_chunks_ += pair_queue_.stolen() + disk_queue_.stolen() +
                          (pass.corotational ? bond_queue_.stolen() : 0);
        split_pairs_.rebalance();
        split_disks_.rebalance();
    }
    if (pass.bonded)
        bonds_.end_step(events_);
}

void World::apply_schedule() {
    // An event scheduled at time `at` takes effect at the first step that starts at or
    // after `at` (with a tolerance of half a step against rounding of the clock).
    const double now = time_ + 0.5 * def_.dt;
    if (hold_schedule) {
        base_u_ = base_v_ = base_a_ = 0.0;
        base_uz_ = base_vz_ = base_az_ = 0.0;
        return;
    }
    for (const auto &r : def_.removals)
        if (now >= r.at)
            wall_on_[static_cast<std::size_t>(r.wall)] = false;
    if (def_.bonds && !bonds_.formed() && now >= def_.bond_form_at)
        bonds_.form(particles, def_.bond_law, def_.materials.bond, def_.materials.count);
    // The base at time t: the floor, the walls, the floor's grains and the driven disks.
    const BaseMotion &m = def_.shaking;
    base_a_ = m.acceleration(time_);
    if (m.vertical_active())
        base_az_ = m.vertical_acceleration(time_);
    if (!moves_base_)
        return;
    base_u_ = m.displacement(time_);
    base_v_ = m.velocity(time_);
    if (moves_base_z_) { // a vertical record: the base moves in z too
        base_uz_ = m.vertical_displacement(time_);
        base_vz_ = m.vertical_velocity(time_);
    }
    auto &p = particles;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if ((p.fixed[i] && p.active[i]) || p.driven[i]) {
            p.x[i] = p.x0[i] + base_u_;
            p.vx[i] = base_v_;
            if (moves_base_z_) {
                p.z[i] = p.z0[i] + base_uz_;
                p.vz[i] = base_vz_;
            }
        }
    }
}

// Two passes, so that threads never write to the same disk: each pair's force is computed
// once into the pair's own slot (and its history updated there; zero when the pair does not
// touch) here; sum_pair_forces then has each disk sum the forces of its pairs in pair order
// (core/incidence.hpp). The pairs' masses are found anew in the contact pass when the list
// was rebuilt or a mass changed, each thread those of its own pairs.
void World::size_pair_slots() {
    // One past the pairs: the zero slot of the incidence table's padding.
    for (auto *slots : {&pair_fx_, &pair_fz_, &pair_ft_}) {
        resize_with_room(*slots, nlist_.pairs().size() + 1);
        slots->back() = 0.0;
    }
    if (def_.contact.rolling()) {
        resize_with_room(pair_tr_, nlist_.pairs().size() + 1);
        pair_tr_.back() = 0.0;
    }
}

void World::prepare_contacts() {
    const auto &pairs = nlist_.pairs();
    refresh_masses_ = sqrt_meff_rebuild_ != nlist_.rebuilds() ||
                      sqrt_meff_masses_ != particles.mass_version ||
                      pair_sqrt_meff_.size() != pairs.size();
    if (refresh_masses_) {
        resize_with_room(pair_sqrt_meff_, pairs.size());
        if (def_.contact.rolling()) {
            resize_with_room(pair_rr_, pairs.size());
            resize_with_room(pair_sqrt_ir_, pairs.size());
        }
        sqrt_meff_rebuild_ = nlist_.rebuilds();
        sqrt_meff_masses_ = particles.mass_version;
    }
    size_pair_slots();
}

namespace {

// What the contacts' pass reads and writes.
struct ContactArrays {
    PairContact *pairs;
    const double *x, *z, *r, *vx, *vz, *omega, *inv_m;
    double *sqrt_meff, *fx, *fz, *ft;
    // With rolling resistance: the pairs' rolling histories and torques, their rolling radii
    // and sqrt(I_r) (found with sqrt(m*)).
    double *mr, *tr, *rr, *sqrt_ir;
    // Zoned only: each disk's material and the pair laws (MaterialTable).
    const std::uint8_t *material;
    const ContactLaw *laws;
    std::uint32_t materials;
};

// Pairs [begin, end): each one's contact force and torque arm into its own slots (zeros for
// a pair that does not touch), its tangential history updated: dropped when the pair has
// separated, kept when both are immovable (grains, driven or lost disks: sqrt(m*) is 0).
// With RefreshMasses, sqrt(m*) found first. Zoned: the law is that of the pair's two materials
// (MaterialTable), looked up per pair; otherwise `law` for every pair. Vectorised: with no
// branch, so that the compiler vectorises the loop, every pair's law evaluated and masks keeping
// what a touching pair's gives; otherwise (scalar code, faster with branches) the pairs that do
// not touch skipped. With Rolling, the rolling resistance too: its torque on the first disk into
// tr, its history mr kept as s is; the pair's R_r and sqrt(I_r) kept in rr and sqrt_ir, found
// with sqrt(m*).
template <bool RefreshMasses, bool Vectorised, bool Rolling, bool Zoned = false>
[[gnu::always_inline]] inline void
contact_slots_of(const ContactLaw law, const double dt, PairContact *__restrict pairs,
                 const double *__restrict x, const double *__restrict z, const double *__restrict r,
                 const double *__restrict vx, const double *__restrict vz,
                 const double *__restrict omega, const double *__restrict inv_m,
                 double *__restrict sqrt_meff, double *__restrict fx, double *__restrict fz,
                 double *__restrict ft, double *__restrict mr, double *__restrict tr,
                 double *__restrict rr, double *__restrict sqrt_ir, std::size_t begin,
                 std::size_t end, const std::uint8_t *__restrict material = nullptr,
                 const ContactLaw *__restrict laws = nullptr, std::uint32_t materials = 0) {
    for (std::size_t k = begin; k < end; ++k) {
        PairContact &pc = pairs[k];
        const std::uint32_t i = pc.i, j = pc.j;
        const ContactLaw &pair_law = [&]() -> const ContactLaw & {
            if constexpr (Zoned)
                return laws[std::size_t{material[i]} * materials + material[j]];
            else
                return law;
        }();
        if constexpr (RefreshMasses) {
            const double inv = inv_m[i] + inv_m[j];
            sqrt_meff[k] = masked(std::sqrt(1.0 / inv), mask_if(inv != 0.0));
            if constexpr (Rolling) {
                rr[k] = ContactLaw::rolling_radius(r[i], r[j]);
                sqrt_ir[k] = ContactLaw::sqrt_rolling_inertia(inv_m[i], r[i], inv_m[j], r[j]);
            }
        }
        const double sq = sqrt_meff[k];
        const double dx = x[j] - x[i];
        const double dz = z[j] - z[i];
        const double d2 = dx * dx + dz * dz;
        const double rs = r[i] + r[j];
        const bool separated = d2 >= rs * rs || d2 == 0.0;
        if constexpr (!Vectorised) {
            if (sq == 0.0 || separated) {
                fx[k] = fz[k] = ft[k] = 0.0;
                if (sq != 0.0)
                    pc.s = 0.0;
                if constexpr (Rolling) {
                    tr[k] = 0.0;
                    if (sq != 0.0)
                        mr[k] = 0.0;
                }
                continue;
            }
        }
        const double dist = std::sqrt(d2);
        const Frame f = frame(dx / dist, dz / dist);
        const double delta = rs - dist; // eq. 2
        const double rvx = vx[j] - vx[i];
        const double rvz = vz[j] - vz[i];
        const double vn = rvx * f.nx + rvz * f.nz;
        const double vt = rvx * f.tx + rvz * f.tz - (r[i] * omega[i] + r[j] * omega[j]);
        double s = pc.s;
        const ContactLaw::Force cf =
            pair_law.evaluate_sqrt_meff<Vectorised>(delta, vn, vt, sq, dt, s);
        // Force on i: -fn n + ft t; on j the opposite. Torques r_i ft and r_j ft.
        const double cfx = -cf.fn * f.nx + cf.ft * f.tx;
        const double cfz = -cf.fn * f.nz + cf.ft * f.tz;
        // The rolling resistance: the relative rotation omega_i - omega_j of the two disks.
        [[maybe_unused]] double m = 0.0, torque = 0.0;
        if constexpr (Rolling) {
            m = mr[k];
            torque = pair_law.rolling_torque<Vectorised>(cf.fn, rr[k], sqrt_ir[k],
                                                         omega[i] - omega[j], dt, m);
        }
        if constexpr (Vectorised) {
            const std::uint64_t moves = mask_if(sq != 0.0);
            const std::uint64_t touches = moves & mask_if(!separated);
            pc.s = select(touches, s, masked(pc.s, ~moves));
            fx[k] = masked(cfx, touches);
            fz[k] = masked(cfz, touches);
            ft[k] = masked(cf.ft, touches);
            if constexpr (Rolling) {
                mr[k] = select(touches, m, masked(mr[k], ~moves));
                tr[k] = masked(torque, touches);
            }
        } else {
            pc.s = s;
            fx[k] = cfx;
            fz[k] = cfz;
            ft[k] = cf.ft;
            if constexpr (Rolling) {
                mr[k] = m;
                tr[k] = torque;
            }
        }
    }
}
template <bool RefreshMasses, bool Vectorised, bool Rolling, bool Zoned = false>
[[gnu::always_inline]] inline void contact_slots_of(const ContactLaw &law, double dt,
                                                    const ContactArrays &a, std::size_t begin,
                                                    std::size_t end) {
    contact_slots_of<RefreshMasses, Vectorised, Rolling, Zoned>(
        law, dt, a.pairs, a.x, a.z, a.r, a.vx, a.vz, a.omega, a.inv_m, a.sqrt_meff, a.fx, a.fz,
        a.ft, a.mr, a.tr, a.rr, a.sqrt_ir, begin, end, a.material, a.laws, a.materials);
}
// Its two versions (core/simd.hpp).
template <bool RefreshMasses, bool Rolling>
void portable_contact_slots(const ContactLaw &law, double dt, const ContactArrays &a,
                            std::size_t begin, std::size_t end) {
    contact_slots_of<RefreshMasses, false, Rolling>(law, dt, a, begin, end);
}
template <bool RefreshMasses, bool Rolling>
MDEM_AVX2 void avx2_contact_slots(const ContactLaw &law, double dt, const ContactArrays &a,
                                  std::size_t begin, std::size_t end) {
    contact_slots_of<RefreshMasses, true, Rolling>(law, dt, a, begin, end);
}
// A zoned world's: scalar, the laws gathered per pair.
template <bool RefreshMasses, bool Rolling>
void zoned_contact_slots(const ContactLaw &law, double dt, const ContactArrays &a,
                         std::size_t begin, std::size_t end) {
    contact_slots_of<RefreshMasses, false, Rolling, true>(law, dt, a, begin, end);
}

} // namespace

template <bool RefreshMasses> void World::contact_slots(std::size_t begin, std::size_t end) {
    auto &p = particles;
    const ContactArrays a{nlist_.pairs().data(),
                          p.x.data(),
                          p.z.data(),
                          p.r.data(),
                          p.vx.data(),
                          p.vz.data(),
                          p.omega.data(),
                          p.inv_m.data(),
                          pair_sqrt_meff_.data(),
                          pair_fx_.data(),
                          pair_fz_.data(),
                          pair_ft_.data(),
                          nlist_.rolling().data(),
                          pair_tr_.data(),
                          pair_rr_.data(),
                          pair_sqrt_ir_.data(),
                          p.material.data(),
                          def_.materials.contact.data(),
                          def_.materials.count};
    const bool avx2 = avx2_in_use();
    const bool rolling = def_.contact.rolling();
    if (def_.materials.zoned()) {
        if (rolling)
            zoned_contact_slots<RefreshMasses, true>(def_.contact, def_.dt, a, begin, end);
        else
            zoned_contact_slots<RefreshMasses, false>(def_.contact, def_.dt, a, begin, end);
    } else if (rolling) {
        if (avx2)
            avx2_contact_slots<RefreshMasses, true>(def_.contact, def_.dt, a, begin, end);
        else
            portable_contact_slots<RefreshMasses, true>(def_.contact, def_.dt, a, begin, end);
    } else if (avx2) {
        avx2_contact_slots<RefreshMasses, false>(def_.contact, def_.dt, a, begin, end);
    } else {
        portable_contact_slots<RefreshMasses, false>(def_.contact, def_.dt, a, begin, end);
    }
}

void World::find_moving() {
    const auto &p = particles;
    moving_.clear();
    for (std::size_t i = 0; i < p.size(); ++i) {
        const bool moves = (p.fixed[i] | p.driven[i]) == 0;
        const bool open = moving_.size() % 2 == 1;
        if (moves != open)
            moving_.push_back(i);
    }
    if (moving_.size() % 2 == 1)
        moving_.push_back(p.size());
    moving_masses_ = p.mass_version;
    moving_n_ = p.size();
}

template <class F> void World::each_moving(std::size_t begin, std::size_t end, F &&f) const {
    // The first run that ends after begin: the first end bound (odd place) above begin.
    auto k = static_cast<std::size_t>(std::upper_bound(moving_.begin(), moving_.end(), begin) -
                                      moving_.begin());
    k &= ~std::size_t{1}; // its start
    for (; k < moving_.size() && moving_[k] < end; k += 2)
        f(std::max(moving_[k], begin), std::min(moving_[k + 1], end));
}

// Each disk's forces from a clean slate: the viscous term, then its contacts in pair order,
// then (Bonds) its bonds in bond order. A pair that does not touch adds +0.0, which leaves
// every sum as it was (a sum that starts at +0.0 never becomes -0.0), so the result is that
// of skipping it; a broken bond's zeros likewise. With Rolling each pair's rolling torque
// follows its tangential force's: its own on the first disk, the opposite on the second.
template <bool Bonds, bool Rolling>
void World::sum_pair_forces(std::size_t begin, std::size_t end) {
    auto &p = particles;
    const Incidence &inc = nlist_.incidence();
    const double c = def_.viscosity;
    // Without the viscous term every sum starts at +0.0, and the padded table (no loop of a
    // length that varies from disk to disk) gives the same sums. Not with bonds: the bonds'
    // own loops, which follow, were then predicted worse, and the bonded step was slower
    // (bench/README.md, "A packing without repetition").
    const bool padded = !Bonds && c == 0.0 && inc.padded();
    each_moving(begin, end, [&](std::size_t a, std::size_t b) {
        for (std::size_t i = a; i < b; ++i) {
            const double ri = p.r[i];
            // The step's forces start here: the viscous term (zero by default), no torque.
            double fx = c > 0.0 ? -c * p.vx[i] : 0.0, fz = c > 0.0 ? -c * p.vz[i] : 0.0, tq = 0.0;
            const auto torque = [&](std::uint32_t k, [[maybe_unused]] std::uint32_t s) {
                tq += ri * pair_ft_[k];
                if constexpr (Rolling) {
                    // The second disk's is the opposite: x - y is x + (-y), bit for bit.
                    const std::uint64_t flip = std::uint64_t{s} << 63;
                    tq += std::bit_cast<double>(std::bit_cast<std::uint64_t>(pair_tr_[k]) ^ flip);
                }
            };
            if (padded)
                inc.add_forces_padded(i, pair_fx_.data(), pair_fz_.data(), fx, fz, torque);
            else
                inc.add_forces(i, pair_fx_.data(), pair_fz_.data(), fx, fz, torque);
            if constexpr (Bonds)
                bonds_.add_forces(i, fx, fz, tq);
            p.fx[i] = fx;
            p.fz[i] = fz;
            p.torque[i] = tq;
        }
    });
}

// The disks within reach of a wall until the list is next found: those whose gap to the
// left or right wall, or to the floor, is below r + 2 skin now. Until the neighbour list is
// rebuilt no disk moves more than skin/2 from where it was at the last rebuild, so less
// than a skin from here, and the walls are found again when they have moved half a skin.
void World::find_disks_near_walls() {
    const auto &p = particles;
    const double u = base_u_, reach = 2.0 * nlist_.skin();
    const std::array<Wall, wall_count> walls = this->walls();
    disks_where(wall_near_, [&](std::size_t i) {
        if (p.fixed[i] || p.driven[i])
            return false;
        const double r = p.r[i] + reach;
        return walls[0].gap(p.x[i], p.z[i]) < r || walls[1].gap(p.x[i], p.z[i]) < r ||
               walls[2].gap(p.x[i], p.z[i]) < r;
    });
    wall_near_rebuild_ = nlist_.rebuilds();
    wall_near_n_ = p.size();
    wall_near_u_ = u;
    wall_near_uz_ = base_uz_;
}

// The disks i, ascending, for which keep(i): each thread tests those of its range of the
// step's disks (whose state is in its cache: a scan of all on one thread takes every line
// of the other's disks from it, and the other takes them back when it next moves them).
template <class Keep> void World::disks_where(std::vector<std::uint32_t> &out, Keep &&keep) {
    const std::size_t n = particles.size();
    const bool split = split_disks_.covers(n);
    const int threads = split ? split_disks_.threads() : 1;
    const auto nt = static_cast<std::size_t>(threads);
    found_.resize(nt);
    in_threads(threads, [&] {
        each_range(nt, [&](std::size_t r) {
            // A vector of its own, moved out and back (found_'s vectors sit side by side).
            std::vector<std::uint32_t> mine = std::move(found_[r]);
            mine.clear();
            const auto t = static_cast<int>(r);
            for (std::size_t i = split ? split_disks_.begin(t) : 0,
                             end = split ? split_disks_.end(t) : n;
                 i < end; ++i)
                if (keep(i))
                    mine.push_back(static_cast<std::uint32_t>(i));
            found_[r] = std::move(mine);
        });
    });
    out.clear();
    for (const auto &part : found_)
        out.insert(out.end(), part.begin(), part.end());
}

void World::prepare_walls() {
    const std::size_t n = particles.size();
    for (std::size_t w = 0; w < wall_count; ++w) {
        if (!wall_on_[w] && !wall_s_clear_[w]) {
            std::fill(wall_s_[w].begin(), wall_s_[w].end(), 0.0);
            std::fill(wall_m_[w].begin(), wall_m_[w].end(), 0.0);
        }
        wall_s_clear_[w] = !wall_on_[w];
    }
    if (wall_near_rebuild_ != nlist_.rebuilds() || wall_near_n_ != n ||
        std::abs(base_u_ - wall_near_u_) > 0.5 * nlist_.skin() ||
        std::abs(base_uz_ - wall_near_uz_) > 0.5 * nlist_.skin())
        find_disks_near_walls();
}

// The walls' forces on the disks wall_near_[begin, end) (each thread those of its own
// disks), the walls in a fixed order in each. Any other disk is out of reach, its histories
// zero already. With rolling resistance a wall resists a disk's rolling on it as a disk
// does, the wall being the second body: R_r = r_i, omega_j = 0, I_r = 1.5 m_i r_i^2.
void World::compute_walls(std::size_t begin, std::size_t end) {
    auto &p = particles;
    const bool rolling = def_.contact.rolling();
    const bool zoned = def_.materials.zoned();
    const double dt = def_.dt;
    const std::array<Wall, wall_count> walls = this->walls(); // they move with the base
    for (std::size_t ii = begin; ii < end; ++ii) {
        const std::size_t i = wall_near_[ii];
        if (p.fixed[i] || p.driven[i])
            continue; // lost or driven since the list was found
        // A wall meets a disk by the disk's own material's law.
        const ContactLaw &law = zoned ? def_.materials.own[p.material[i]] : def_.contact;
        for (std::size_t w = 0; w < wall_count; ++w) {
            if (!wall_on_[w])
                continue;
            auto &hist = wall_s_[w];
            const Wall &wall = walls[w];
            const double gap = wall.gap(p.x[i], p.z[i]);
            const double delta = p.r[i] - gap;
            // Wall::touches, on the overlap the law needs.
            if (!wall.spans(p.x[i], p.z[i]) || delta <= 0.0 || gap < -p.r[i]) {
                hist[i] = 0.0;
                if (rolling)
                    wall_m_[w][i] = 0.0;
                continue;
            }
            // n points from the disk centre towards the wall.
            const Frame f = frame(wall.nx, wall.nz);
            // The wall is the second body, infinitely massive, moving at (vx, vz) (with vz = 0,
            // -(v - 0) is -v bit for bit).
            const double rvx = wall.vx - p.vx[i], rvz = -(p.vz[i] - wall.vz);
            const double vn = rvx * f.nx + rvz * f.nz;
            const double vt = rvx * f.tx + rvz * f.tz - p.r[i] * p.omega[i];
            const ContactLaw::Force cf = law.evaluate(delta, vn, vt, p.m[i], dt, hist[i]);
            p.fx[i] += -cf.fn * f.nx + cf.ft * f.tx;
            p.fz[i] += -cf.fn * f.nz + cf.ft * f.tz;
            p.torque[i] += p.r[i] * cf.ft;
            if (rolling)
                p.torque[i] += law.rolling_torque(
                    cf.fn, p.r[i], ContactLaw::sqrt_rolling_inertia(p.inv_m[i], p.r[i], 0.0, 1.0),
                    p.omega[i], dt, wall_m_[w][i]);
        }
    }
}

namespace {

// Semi-implicit (symplectic) Euler, eq. 13: v(t+dt) = v(t) + dt F(t)/m, then
// x(t+dt) = x(t) + dt v(t+dt); the same for the rotation; for the disks [a, b), under the
// acceleration (gx, gz) (m/s^2). The constants come by value, so that the loop holds them in
// registers however the compiler inlines its callers (the stores to the disks' arrays could
// otherwise change them for all it knows).
void integrate_disks(ParticleStore &p, std::size_t a, std::size_t b, double dt, double gx,
                     double gz) {
    for (std::size_t i = a; i < b; ++i) {
        const double vx = p.vx[i] + dt * (p.fx[i] * p.inv_m[i] + gx);
        const double vz = p.vz[i] + dt * (p.fz[i] * p.inv_m[i] + gz);
        const double w = p.omega[i] + dt * p.torque[i] * p.inv_i[i];
        p.vx[i] = vx;
        p.vz[i] = vz;
        p.omega[i] = w;
        p.x[i] += dt * vx;
        p.z[i] += dt * vz;
        p.theta[i] += dt * w;
    }
}

} // namespace

void World::integrate(std::size_t begin, std::size_t end) {
    const double dt = def_.dt;
    // The inertial input: the frame of the base, with the body force -m a(t) (and -m a_z(t)
    // with a vertical record).
    const bool inertial = def_.shaking_input == ShakingInput::inertial;
    const double gx = def_.gx - (inertial ? base_a_ : 0.0);
    const double gz = def_.gz - (inertial ? base_az_ : 0.0);
    // Fixed and driven disks keep their state (the schedule moves the driven ones).
    each_moving(begin, end, [&](std::size_t a, std::size_t b) {
        integrate_disks(particles, a, b, dt, gx, gz);
    });
}

// A disk that has gone past the end of the floor and fallen below it never comes back:
// it is taken out of the simulation (and counted as lost).
void World::deactivate_fallen() {
    auto &p = particles;
    const double floor_end = wall(WallId::bottom).end;
    disks_where(fallen_, [&](std::size_t i) {
        return !(p.fixed[i] || p.driven[i] || !p.active[i]) && p.x[i] > floor_end &&
               p.z[i] < -2.0 * p.r[i];
    });
    for (const std::uint32_t i : fallen_) {
        p.fix(i);
        p.active[i] = 0;
        ++lost_;
    }
}

std::size_t World::contact_count() const {
    const auto &p = particles;
    std::size_t c = 0;
    for (const auto &pc : nlist_.pairs()) {
        const double dx = p.x[pc.j] - p.x[pc.i];
        const double dz = p.z[pc.j] - p.z[pc.i];
        const double rs = p.r[pc.i] + p.r[pc.j];
        c += (dx * dx + dz * dz < rs * rs) ? 1U : 0U;
    }
    const std::array<Wall, wall_count> walls = this->walls();
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.fixed[i] || p.driven[i])
            continue;
        for (std::size_t w = 0; w < wall_count; ++w)
            c += (wall_on_[w] && walls[w].touches(p.x[i], p.z[i], p.r[i])) ? 1U : 0U;
    }
    return c;
}

WorldStateView World::state() const {
    return {.particles = particles,
            .pairs = nlist_.pairs(),
            .x_ref = nlist_.x_ref(),
            .z_ref = nlist_.z_ref(),
            .wall_s = wall_s_,
            .pair_rolling = nlist_.rolling(),
            .wall_rolling = wall_m_,
            .wall_on = wall_on_,
            .time = time_,
            .steps = steps_,
            .lost = lost_,
            .bonds_formed = bonds_.formed(),
            .bonds = bonds_.bonds(),
            .bond_theta_ref = bonds_.theta_ref(),
            .bonds_formed_count = bonds_.formed_count(),
            .breaks = bonds_.break_counts(),
            .bonds_breakable = bonds_breakable};
}

void World::restore(WorldState st) {
    swap_in(st);
}

void World::swap_in(WorldState &st) {
    if (st.bonds_formed && def_.bond_law.corotational &&
        st.bond_theta_ref.size() != st.particles.size())
        throw std::invalid_argument(
            "bonds.frame: the saved state has no reference rotations for corotational bonds "
            "(was it written with bonds.frame = \"fixed\"?)");
    sqrt_meff_rebuild_ = ~std::uint64_t{0}; // the pairs' masses are computed anew
    wall_near_rebuild_ = ~std::uint64_t{0}; // and the disks near the walls found again
    moving_masses_ = ~std::uint64_t{0};     // and the runs of moving disks
    wall_s_clear_ = {};
    std::swap(particles, st.particles);
    nlist_.swap_in(st.pairs, st.x_ref, st.z_ref, st.pair_rolling);
    std::swap(wall_s_, st.wall_s);
    // A state saved without rolling resistance continues with its rolling springs at rest.
    const std::size_t rolling_n = def_.contact.rolling() ? particles.size() : 0;
    for (std::size_t w = 0; w < wall_count; ++w) {
        std::swap(wall_m_[w], st.wall_rolling[w]);
        if (wall_m_[w].size() != rolling_n)
            wall_m_[w].assign(rolling_n, 0.0);
    }
    wall_on_ = st.wall_on;
    time_ = st.time;
    steps_ = st.steps;
    lost_ = st.lost;
    if (st.bonds_formed)
        bonds_.swap_in(st.bonds, st.bond_theta_ref, def_.bond_law, st.bonds_formed_count, st.breaks,
                       def_.materials.bond, def_.materials.count);
    bonds_breakable = st.bonds_breakable;
    initialised_ = true;
}

std::optional<Blowup> World::find_blowup(double max_step_fraction) const {
    const auto &p = particles;
    const double dt = def_.dt;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (!std::isfinite(p.x[i]) || !std::isfinite(p.z[i]))
            return Blowup{i, "a non-finite position"};
        if (!std::isfinite(p.vx[i]) || !std::isfinite(p.vz[i]) || !std::isfinite(p.omega[i]))
            return Blowup{i, "a non-finite velocity"};
        const double step = std::sqrt(p.vx[i] * p.vx[i] + p.vz[i] * p.vz[i]) * dt;
        if (step > max_step_fraction * p.r[i])
            return Blowup{i, "a step longer than half its radius"};
    }
    return std::nullopt;
}

double World::kinetic_energy() const {
    const auto &p = particles;
    double e = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.fixed[i])
            continue;
        e += 0.5 * p.m[i] * (p.vx[i] * p.vx[i] + p.vz[i] * p.vz[i]);
        e += 0.25 * p.m[i] * p.r[i] * p.r[i] * p.omega[i] * p.omega[i];
    }
    return e;
}

double World::max_speed() const {
    const auto &p = particles;
    double v2 = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (!p.fixed[i])
            v2 = std::max(v2, p.vx[i] * p.vx[i] + p.vz[i] * p.vz[i]);
    return std::sqrt(v2);
}

double stable_dt_damped_oscillator(double w2, double gamma) {
    if (w2 <= 0.0)
        return std::numeric_limits<double>::infinity();
    return 2.0 * (std::sqrt(gamma * gamma + w2) - gamma) / w2;
}

void SpringRow::add(double k, double zeta, double inv_mi, double inv_mj) {
    // Gershgorin bound on the mass-normalised stiffness and damping matrices: a spring k
    // between disks i and j contributes k (1/m_i + 1/sqrt(m_i m_j)) to disk i's row.
    const double row = inv_mi + std::sqrt(inv_mi * inv_mj);
    const double meff = 1.0 / (inv_mi + inv_mj);
    w2 += k * row;
    gamma += zeta * std::sqrt(k * meff) * row; // c = 2 zeta sqrt(k m*), gamma = c row / 2
    ++springs;
}

double SpringRow::stable_dt() const {
    return stable_dt_damped_oscillator(w2, gamma);
}

double stable_dt_estimate(const ContactLaw &law, double radius, double density,
                          std::size_t neighbours) {
    const double inv_m = 1.0 / (std::numbers::pi * radius * radius * density);
    SpringRow row;
    for (std::size_t k = 0; k < neighbours; ++k)
        row.add_contact(law, inv_m, inv_m);
    return row.stable_dt();
}

StabilityLimit stability_limit(const World &world, double gap) {
    const auto &p = world.particles;
    const std::size_t n = p.size();
    const WorldDef &def = world.def();
    const MaterialTable &mt = def.materials;
    const auto pair_law = [&](std::size_t i, std::size_t j) -> const ContactLaw & {
        return mt.zoned() ? mt.contact[mt.pair(p.material[i], p.material[j])] : def.contact;
    };
    std::vector<SpringRow> rows(n);
    for (const auto &pc : world.neighbours().pairs()) {
        const double dx = p.x[pc.j] - p.x[pc.i];
        const double dz = p.z[pc.j] - p.z[pc.i];
        const double rs = (p.r[pc.i] + p.r[pc.j]) * (1.0 + gap);
        if (dx * dx + dz * dz > rs * rs)
            continue;
        const ContactLaw &law = pair_law(pc.i, pc.j);
        if (!p.fixed[pc.i])
            rows[pc.i].add_contact(law, p.inv_m[pc.i], p.inv_m[pc.j]);
        if (!p.fixed[pc.j])
            rows[pc.j].add_contact(law, p.inv_m[pc.j], p.inv_m[pc.i]);
    }
    // A bond is two undamped springs, normal and tangential, in orthogonal directions. A
    // corotational bond's tangential spring also turns the disks, as a contact's does, with
    // the lever rho r_i = |d| r_i / (r_i + r_j): on I = m r^2 / 2 the Gershgorin rows of
    // translation and rotation give k_cs max(1 + sqrt2 rho, 2 rho^2 + sqrt2 rho) (2 + sqrt2
    // at rho = 1, the contact's factor).
    for (const Bond &b : world.bonds().bonds()) {
        const BondLaw &bl = world.bonds().law_of(p, b);
        double ks = bl.kcs;
        if (bl.corotational) {
            const double rho = b.dlen / (p.r[b.i] + p.r[b.j]);
            const double s2 = std::numbers::sqrt2 * rho;
            ks *= std::max(1.0 + s2, 2.0 * rho * rho + s2);
        }
        const double k_bond = std::max(bl.kcn, ks);
        rows[b.i].add(k_bond, 0.0, p.inv_m[b.i], p.inv_m[b.j]);
        rows[b.j].add(k_bond, 0.0, p.inv_m[b.j], p.inv_m[b.i]);
    }
    StabilityLimit out;
    const std::array<Wall, wall_count> box = world.walls();
    for (std::size_t i = 0; i < n; ++i) {
        if (p.fixed[i] || !p.active[i])
            continue;
        std::size_t walls = 0;
        for (std::size_t w = 0; w < wall_count; ++w)
            if (world.wall_active(static_cast<WallId>(w)) &&
                box[w].reaches(p.x[i], p.z[i], p.r[i], p.r[i] * (1.0 + gap)))
                ++walls;
        walls = std::max<std::size_t>(walls, 1);
        const std::size_t contacts = rows[i].springs;
        const ContactLaw &own = mt.zoned() ? mt.own[p.material[i]] : def.contact;
        for (std::size_t k = 0; k < walls; ++k)
            rows[i].add_contact(own, p.inv_m[i], 0.0);
        const double h = rows[i].stable_dt();
        if (h < out.dt) {
            out.dt = h;
            out.disk = i;
            out.springs = contacts + walls;
        }
    }
    return out;
}

} // namespace mdem
