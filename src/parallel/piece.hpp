// Piece is one rank's share of a world cut among processes (parallel/grid.hpp: slabs along x,
// cut along z too where the domain is tall): the disks whose centres lie in its piece (its
// own), with ghost copies of the others' disks within the
// interaction reach of its edges and of its disks' bond partners, all stored in the order of
// the whole world's disks. Its World steps them all; the exchange (core/world.hpp's
// PieceExchange) makes the skin test the whole domain's, deals the disks, their contact
// histories and bonds anew among the ranks at each rebuild of the neighbour list (the cuts
// moved so that the pieces hold equal numbers of disks), and gives the ghosts their owners'
// state after each update. Each disk's sums run over the same pairs and bonds in the same
// order as in the whole world (docs/physics.md, "Ranks and determinism"), so every disk
// ends each step with the same bits on any number of ranks.
#pragma once

#include "core/world.hpp"
#include "parallel/grid.hpp"
#include "parallel/transport.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace mdem {

// What a piece exchanged over its steps, for the scaling model (bench/README.md).
struct PieceTraffic {
    std::uint64_t steps = 0;
    std::uint64_t ghost_bytes = 0, ghost_messages = 0; // the ghosts' updates, sent
    std::uint64_t deals = 0, deal_bytes = 0;           // the redistributions, sent
    std::uint64_t collectives = 0;                     // the skin tests' reductions
};

class Piece final : public PieceExchange {
public:
    // The whole world, the same on every rank (built or restored identically), cut among
    // the transport's ranks; this rank's piece taken from it.
    Piece(const World &whole, Transport &transport);
    Piece(const Piece &) = delete;
    Piece &operator=(const Piece &) = delete;
    ~Piece() override;

    World &world() { return local_; }
    const World &world() const { return local_; }
    // One step of the whole domain (collective).
    void step();

    // Collective figures of the whole domain.
    double max_speed();
    bool any_blowup();
    // The whole state on rank 0 (`everywhere`: on every rank): `whole` restored from the
    // pieces (its clock taken from this piece's), and the crack events of the steps since the
    // last gather appended to `cracks` in the order the whole world would give them.
    // Collective; elsewhere only the clock is taken.
    void gather(World &whole, std::vector<CrackEvent> &cracks, bool everywhere = false);
    // The state of the given disks (storage indices of the whole world) into `whole` on
    // rank 0, with the clock; collective.
    void gather_disks(std::span<const std::size_t> disks, World &whole);

    std::size_t own_count() const { return own_n_; }
    std::size_t ghost_count() const { return local_.particles.size() - own_n_; }
    const PieceGrid &grid() const { return grid_; }
    // The x cuts between the slabs.
    const std::vector<double> &cuts() const { return grid_.x_cuts; }
    const PieceTraffic &traffic() const { return traffic_; }
    Transport &transport() { return t_; }

    // PieceExchange
    bool any_moved(bool here) override;
    void redistribute(World &w) override;
    void update_ghosts(World &w) override;

private:
    struct Source; // what a deal takes the disks from
    void deal(const Source &src, bool exchange);
    void plan_ghosts();
    void warm_buffers();
    std::size_t local_of(std::uint64_t global) const; // npos when not held
    std::uint64_t global_of_id(std::int64_t id) const;
    void take_events();

    Transport &t_;
    World local_;
    std::size_t whole_n_ = 0;
    double reach_ = 0.0; // m: how far beyond its slab a piece holds ghosts
    PieceGrid grid_;
    std::vector<std::uint64_t> global_; // each local disk's storage index in the whole world
    std::vector<std::uint8_t> own_;     // 1: this piece's own disk
    std::size_t own_n_ = 0;
    // The (id, place) of the disks held, sorted by id: crack events name disks by id.
    std::vector<std::pair<std::int64_t, std::uint32_t>> ids_;
    // The ghosts' updates: the own disks each peer holds as ghosts, and the ghosts each peer
    // owns, both in storage order, with their buffers.
    struct Link {
        int rank = 0;
        std::vector<std::uint32_t> disks;
        std::vector<double> buffer;
    };
    std::vector<Link> send_, recv_;
    // The bonds' figures of the whole world: formed, and broken by branch.
    std::uint64_t formed_ = 0;
    std::array<std::uint64_t, 3> breaks_{};
    std::array<std::uint64_t, 3> breaks_here_{}; // by this piece's own bonds since a gather
    bool bonds_formed_ = false;
    struct Pending {
        std::uint64_t step, gi, gj;
        CrackEvent event;
    };
    std::vector<Pending> pending_;
    PieceTraffic traffic_;
    struct Buffers;
    std::unique_ptr<Buffers> buf_;
};

} // namespace mdem
