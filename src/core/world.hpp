// World owns a simulation in progress: the disks, the walls, the contact list with its
// tangential history, the clock. step() advances it by one fixed time step. The world never
// opens a file or prints: callers read its state and write what they need.
#pragma once

#include "core/base_motion.hpp"
#include "core/bond_network.hpp"
#include "core/chunk_queue.hpp"
#include "core/contact_law.hpp"
#include "core/materials.hpp"
#include "core/neighbour_list.hpp"
#include "core/particle_store.hpp"
#include "core/wall.hpp"
#include "core/work_split.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace mdem {

struct WallRemoval {
    WallId wall = WallId::right;
    double at = 0.0; // s
};

// How the base shaking reaches the soil.
enum class ShakingInput : std::uint8_t {
    base_layer, // the floor, the walls and the driven disks move with the base
    floor,      // the floor and the walls move; friction alone transmits the motion
    inertial,   // nothing moves; a body force -m a(t) acts on every disk
};

struct WorldDef {
    double dt = 2.0e-4;          // s
    double gx = 0.0, gz = -9.81; // m/s^2
    ContactLaw contact;          // primary structure
    double viscosity = 0.0;      // N s/m per metre: global dashpot on each disk's velocity
    double skin = 0.025;         // m: neighbour-list skin
    BoxDef box;
    std::vector<WallRemoval> removals;
    // Secondary structure: formed at bond_form_at (s) when enabled.
    bool bonds = false;
    BondLaw bond_law;
    double bond_form_at = 0.0;
    // Base shaking (off when its amplitude is zero and it has no record), horizontal and,
    // with a vertical record, vertical.
    BaseMotion shaking;
    ShakingInput shaking_input = ShakingInput::base_layer;
    // Material zones: the laws of each pair of materials (ParticleStore::material), material
    // 0 being `contact` and `bond_law`; none (count <= 1): those two for every pair.
    MaterialTable materials;
};

// The stages of step(), in the order in which it runs them (docs/physics.md, "Order of the
// stages in a step"); `wait` is not a stage but the main thread's time in the force pass
// that was not its own work (starting the threads, the barriers, the end of the pass).
enum class Stage : std::uint8_t { schedule, neighbours, contacts, walls, bonds, integrate, wait };

// Seconds spent in each stage of step(), summed over the run (with World::profiling).
struct StageProfile {
    double schedule = 0.0;   // walls removed, bonds formed, the base placed
    double neighbours = 0.0; // the disks cut among the threads, the skin test, the rebuilds
    double contacts = 0.0;   // the pairs' forces and each disk's sums of them
    double walls = 0.0;
    double bonds = 0.0; // forces and break checks
    double integrate = 0.0;
    double wait = 0.0;

    static constexpr std::size_t count = 7;
    // The stages' names, in Stage order.
    static constexpr std::array<const char *, count> names = {
        "schedule", "neighbours", "contacts", "walls", "bonds", "integrate", "wait"};
    static constexpr const char *name(Stage s) { return names[static_cast<std::size_t>(s)]; }
    // The seconds in Stage order (as `names`).
    std::array<double, count> seconds() const {
        return {schedule, neighbours, contacts, walls, bonds, integrate, wait};
    }
    double seconds(Stage s) const { return seconds()[static_cast<std::size_t>(s)]; }
};

// Everything that determines how a world continues: a checkpoint holds one, and a world
// restored from it steps on bit for bit as the original would have.
struct WorldState {
    ParticleStore particles;
    std::vector<PairContact> pairs;
    std::vector<double> x_ref, z_ref;
    std::array<std::vector<double>, wall_count> wall_s;
    // The rolling springs' torques (N m), with rolling resistance only (else empty): each
    // pair's on its first disk, in pair order, and each wall's on each disk.
    std::vector<double> pair_rolling;
    std::array<std::vector<double>, wall_count> wall_rolling;
    std::array<bool, wall_count> wall_on{};
    double time = 0.0;
    std::uint64_t steps = 0;
    std::size_t lost = 0;
    bool bonds_formed = false;
    std::vector<Bond> bonds;
    std::vector<double> bond_theta_ref; // corotational bonds only
    std::size_t bonds_formed_count = 0;
    BondNetwork::BreakCounts breaks{}; // by branch: tension, shear stretched, shear compressed
    bool bonds_breakable = true;
};

// A world's state read in place: the fields of WorldState, referring to the world's own
// arrays (valid while the world does not step). Checkpoints are written from it, without a
// copy of the state.
struct WorldStateView {
    const ParticleStore &particles;
    const std::vector<PairContact> &pairs;
    const std::vector<double> &x_ref, &z_ref;
    const std::array<std::vector<double>, wall_count> &wall_s;
    const std::vector<double> &pair_rolling;
    const std::array<std::vector<double>, wall_count> &wall_rolling;
    std::array<bool, wall_count> wall_on;
    double time;
    std::uint64_t steps;
    std::size_t lost;
    bool bonds_formed;
    const std::vector<Bond> &bonds;
    const std::vector<double> &bond_theta_ref;
    std::size_t bonds_formed_count;
    BondNetwork::BreakCounts breaks;
    bool bonds_breakable;
};

// The hooks by which a world that is one piece of a domain cut among processes (ranks) meets
// the other pieces (parallel/piece.hpp). Its disks are the piece's own and copies (ghosts) of
// the others' near its edges, stored in the order of the whole world's; the step computes
// every pair and bond it holds and moves every disk, and the ghosts are then given their
// owners' new state. The neighbour list's skin test and its rebuilds are the whole domain's.
class World;

class PieceExchange {
public:
    virtual ~PieceExchange() = default;
    // Whether a disk of any piece has moved past half the skin (`here`: one of this
    // piece's): the same answer on every rank.
    virtual bool any_moved(bool here) = 0;
    // In place of the neighbour list's rebuild: the disks, their histories and bonds dealt
    // anew among the pieces (World::swap_in) and the list found again (rebuild_list).
    virtual void redistribute(World &w) = 0;
    // After the update: the ghosts given their owners' state at t + dt.
    virtual void update_ghosts(World &w) = 0;
};

// Why a world's state cannot go on.
struct Blowup {
    std::size_t disk; // storage index
    const char *what; // what was seen
};

class World {
public:
    explicit World(WorldDef def);

    ParticleStore particles;

    // Must be called once after the disks are in place and before the first step.
    void initialise();
    void step();

    double time() const { return time_; }
    std::uint64_t steps() const { return steps_; }
    const WorldDef &def() const { return def_; }
    bool wall_active(WallId w) const { return wall_on_[static_cast<std::size_t>(w)]; }
    void set_wall_active(WallId w, bool on) { wall_on_[static_cast<std::size_t>(w)] = on; }
    double wall_position(WallId w) const { return wall(w).at; }
    // A wall where the base stands at the current time (core/wall.hpp), active or not.
    Wall wall(WallId w) const {
        return Wall::of(def_.box, w, base_u_, base_v_, base_uz_, base_vz_);
    }
    std::array<Wall, wall_count> walls() const {
        return box_walls(def_.box, base_u_, base_v_, base_uz_, base_vz_);
    }
    // Horizontal displacement and velocity of the base (floor, walls, driven disks) at the
    // current time: zero unless shaking moves them.
    double base_offset() const { return base_u_; }
    double base_velocity() const { return base_v_; }
    // The base acceleration during the last step (at its start).
    double base_acceleration() const { return base_a_; }
    // The same of the vertical base motion (zero without a vertical record).
    double base_offset_z() const { return base_uz_; }
    double base_velocity_z() const { return base_vz_; }
    double base_acceleration_z() const { return base_az_; }
    // Restarts the clock at zero (after a stabilising stage) and makes the current positions
    // the reference for displacements and for the base motion.
    void reset_clock();

    // Number of disk-disk and disk-wall pairs with positive overlap after the last step.
    std::size_t contact_count() const;
    double kinetic_energy() const; // J per metre, translation and rotation, mobile disks
    double max_speed() const;      // m/s, mobile disks
    std::size_t lost_count() const { return lost_; }

    const NeighbourList &neighbours() const { return nlist_; }

    // The state as it stands, read in place (nothing is copied).
    WorldStateView state() const;
    // Restores a state taken from a world built with the same definition.
    void restore(WorldState st);
    // The same, the world taking the contents of `st` and leaving its old state's arrays
    // there (their memory kept for a caller that restores again and again: a piece's deals).
    void swap_in(WorldState &st);

    // A state that cannot be trusted: a non-finite position or velocity, or a disk that
    // moved more than `max_step_fraction` of its radius in the last step.
    std::optional<Blowup> find_blowup(double max_step_fraction = 0.5) const;
    const BondNetwork &bonds() const { return bonds_; }
    BondNetwork &bonds() { return bonds_; }
    // Bonds break only while this is true.
    bool bonds_breakable = true;
    // A stabilising stage: while true no wall is removed and the base does not move (the stage
    // decides whether bonds break, through bonds_breakable).
    bool hold_schedule = false;
    // The bonds that broke in the last step; cleared at the start of each step.
    const std::vector<CrackEvent> &step_events() const { return events_; }

    bool profiling = false;
    const StageProfile &profile() const { return profile_; }

    // Makes this world one piece of a decomposed domain (nullptr: the whole domain again).
    void attach(PieceExchange *exchange) { exchange_ = exchange; }
    // The neighbour list found anew for the disks as they are, with the pairs' histories
    // carried over from the list as it stands (a piece's redistribution calls it after
    // restore).
    void rebuild_list();
    // The clock and the base's place and motion of another world at the same step (a world
    // that holds the whole domain, gathered from its pieces).
    void take_clock(const World &from);
    // The chunks of disks a thread took from another's range (core/chunk_queue.hpp), summed
    // over the steps: a measure of how unevenly the threads ran.
    std::uint64_t stolen_chunks() const { return stolen_chunks_; }

private:
    void apply_schedule();
    void prepare_splits(); // the step's two cuts of the disks among the threads
    // The forces and the update to t + dt, in one pass of the threads over their ranges of
    // disks (WorkSplit), with one barrier between the pair forces and their sums; with
    // test_skin, the neighbour list's skin test first (and a barrier), and on a disk moved
    // too far the list rebuilt and the pass run again without it. Its pieces, in order, are
    // below; those that take a Pass run on each of its threads.
    void forces_and_update(bool test_skin);
    struct Pass;
    struct PassTimes;
    Pass begin_pass(bool test_skin);
    bool skin_moved(const Pass &pass, PassTimes &own);
    void pair_stage(const Pass &pass, PassTimes &own);
    void slots(const Pass &pass, PassTimes &own, std::size_t a, std::size_t b, std::size_t ru);
    void corotational_bond_stage(const Pass &pass, PassTimes &own);
    void disk_stage(const Pass &pass, PassTimes &own);
    void rebuild_neighbours(const Pass &pass);
    void find_list(); // the list found anew on the threads of split_pairs_
    void end_pass(const Pass &pass, const PassTimes &main);
    void prepare_contacts();
    void size_pair_slots(); // the pairs' force slots at the list's length
    template <bool RefreshMasses> void contact_slots(std::size_t begin, std::size_t end);
    template <bool Bonds, bool Rolling> void sum_pair_forces(std::size_t begin, std::size_t end);
    void prepare_walls();
    void compute_walls(std::size_t begin, std::size_t end);
    void integrate(std::size_t begin, std::size_t end);
    void deactivate_fallen();
    // Calls f(a, b) for each run [a, b) of moving disks (neither fixed nor driven) within
    // [begin, end), in order.
    template <class F> void each_moving(std::size_t begin, std::size_t end, F &&f) const;
    void find_moving();

    WorldDef def_;
    NeighbourList nlist_;
    // Each pair's force on its first disk and tangential force this step (N; zeros when the
    // pair does not touch): contact_slots writes them, sum_pair_forces sums them.
    std::vector<double> pair_fx_, pair_fz_, pair_ft_;
    // With rolling resistance, each pair's rolling torque on its first disk this step (N m;
    // the second gets the opposite), written and summed as the others.
    std::vector<double> pair_tr_;
    // With rolling resistance, each pair's rolling radius R_r (m) and sqrt(I_r), refreshed
    // with pair_sqrt_meff_.
    std::vector<double> pair_rr_, pair_sqrt_ir_;
    // sqrt of each pair's effective mass, for the dashpots; refreshed when the list is
    // rebuilt or a mass changes (0 for two immovable bodies).
    std::vector<double> pair_sqrt_meff_;
    std::uint64_t sqrt_meff_rebuild_ = ~std::uint64_t{0}, sqrt_meff_masses_ = 0;
    bool refresh_masses_ = false; // this step's contact pass finds them anew
    // The runs of disks that forces move, as ascending bounds b0, e0, b1, e1, ...: found
    // again when a disk is added, fixed or driven. Nothing else of the step reads the forces
    // on the other disks (infinite masses), so the sums and the update skip them: the floor's
    // grains, stored after the soil, were read by one thread and written by the other.
    std::vector<std::size_t> moving_;
    std::uint64_t moving_masses_ = ~std::uint64_t{0};
    std::size_t moving_n_ = 0;
    BondNetwork bonds_;
    std::vector<CrackEvent> events_;
    std::array<bool, wall_count> wall_on_{};
    // Tangential spring force of each disk against each wall (N), the wall contact history.
    std::array<std::vector<double>, wall_count> wall_s_;
    std::array<bool, wall_count> wall_s_clear_{}; // an inactive wall's history is all zero
    // With rolling resistance, the rolling spring's torque of each disk against each wall
    // (N m); else empty.
    std::array<std::vector<double>, wall_count> wall_m_;
    // The disks that can touch a wall before the list is found again (ascending).
    std::vector<std::uint32_t> wall_near_;
    std::uint64_t wall_near_rebuild_ = ~std::uint64_t{0};
    std::size_t wall_near_n_ = 0;
    double wall_near_u_ = 0.0, wall_near_uz_ = 0.0;
    void find_disks_near_walls();
    template <class Keep> void disks_where(std::vector<std::uint32_t> &out, Keep &&keep);
    std::vector<std::vector<std::uint32_t>> found_; // per range of disks, disks_where's
    std::vector<std::uint32_t> fallen_;
    double time_ = 0.0;
    double base_u_ = 0.0, base_v_ = 0.0, base_a_ = 0.0; // at time_
    double base_uz_ = 0.0, base_vz_ = 0.0, base_az_ = 0.0;
    bool moves_base_ = false, moves_base_z_ = false;
    std::uint64_t steps_ = 0;
    std::size_t lost_ = 0;
    bool initialised_ = false;
    StageProfile profile_;
    // The disks cut among the threads twice: for the pair and bond forces (the pairs and
    // bonds whose first disk is in a thread's range), and for the sums, walls and update
    // (the disks of the range). The two halves of the pass cost differently per disk
    // (pairs per disk vary through a packing), so each is balanced by its own times.
    WorkSplit split_pairs_, split_disks_;
    // The ranges of the splits handed out in chunks to the threads: the pairs' and bonds'
    // slots (the bonds' in a pass of their own after the corotational law's angles), the sums
    // and the update.
    ChunkQueue pair_queue_, bond_queue_, disk_queue_;
    std::uint64_t stolen_chunks_ = 0;
    PieceExchange *exchange_ = nullptr;
    bool any_moved_ = false; // the skin test's answer over every piece
};

// Stability of the explicit scheme for a disk: the largest dt for which semi-implicit Euler
// stays bounded on the disk's own springs and dashpots (see docs/physics.md).
struct StabilityLimit {
    double dt = std::numeric_limits<double>::infinity(); // s
    std::size_t disk = 0;                                // storage index of the limiting disk
    std::size_t springs = 0;                             // its contacts counted
};

// Largest stable dt for a damped oscillator x'' + 2 gamma x' + w2 x = 0 under semi-implicit
// Euler: dt < 2 (sqrt(gamma^2 + w2) - gamma) / w2.
double stable_dt_damped_oscillator(double w2, double gamma);

// One disk's row of the mass-normalised stiffness and damping matrices, bounded by
// Gershgorin's theorem: the squared frequency w2 and damping rate gamma it can reach.
struct SpringRow {
    double w2 = 0.0, gamma = 0.0;
    std::size_t springs = 0;
    // A spring k (N/m) with damping ratio zeta between a disk of inverse mass inv_mi and a
    // body of inv_mj (0: a wall).
    void add(double k, double zeta, double inv_mi, double inv_mj);
    // A contact of the primary structure: the tangential spring acts at the rim, where it
    // couples translation and rotation.
    // The rotation row of one rim contact, in mass-normalised coordinates (ks/m)[[1, sqrt 2],
    // [sqrt 2, 2]], has the row sum (2 + sqrt 2) ks/m, so a contact counts as
    // max(kn, (2 + sqrt 2) ks). The rolling spring k_r = 2.25 k_n mu_r^2 R_r^2 between the
    // two rotations adds k_r (1 / I_i + 1 / sqrt(I_i I_j)) to the rotation row, which is at
    // most 4.5 mu_r^2 k_n / m_i (R_r <= r_i, r_j; I = m r^2 / 2), so the rotation row counts
    // (2 + sqrt 2) ks + 4.5 mu_r^2 kn.
    void add_contact(const ContactLaw &law, double inv_mi, double inv_mj) {
        add(std::max(law.kn, (2.0 + std::numbers::sqrt2) * law.ks + 2.0 * law.kr_per_r2), law.zeta,
            inv_mi, inv_mj);
    }
    double stable_dt() const;
};

// The limit for a disk of `radius` held by `neighbours` contacts with disks of its own size:
// the estimate used before a packing exists (gravity deposition).
double stable_dt_estimate(const ContactLaw &law, double radius, double density,
                          std::size_t neighbours);

// The limit over all mobile disks of the world in its current state: every pair closer than
// contact (plus a relative gap `gap`), every wall it touches, at least one contact with an
// immovable body per disk, since every disk lands on something, and every bond.
StabilityLimit stability_limit(const World &world, double gap = 1.0e-3);

} // namespace mdem
