// Transport is what a domain cut among processes needs of the processes' messaging: a few
// collectives and the exchange of fixed-size arrays with known peers. The MPI implementation
// (parallel/mpi_transport.hpp) is one; a piece of the domain (parallel/piece.hpp) sees only
// this interface, so that another back end (a GPU's, a test's) can carry the same exchange.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mdem {

using Bytes = std::vector<char>;

class Transport {
public:
    virtual ~Transport() = default;
    virtual int rank() const = 0;
    virtual int size() const = 0;

    // Collectives: every rank calls each, in the same order.
    virtual bool any(bool here) = 0;
    virtual double max(double here) = 0;
    virtual double min(double here) = 0;
    // Element-wise sums over the ranks, in place (integers: exact in any order).
    virtual void sum(std::span<std::uint64_t> values) = 0;
    // to[r] sent to each rank r (to[rank()] handed over without a message); returns what
    // each rank sent to this one, by rank.
    virtual std::vector<Bytes> all_to_all(std::vector<Bytes> to) = 0;
    // Each rank's bytes, by rank, into `all` on rank 0 (its buffers' memory kept; emptied
    // elsewhere).
    virtual void gather(const Bytes &mine, std::vector<Bytes> &all) = 0;
    // Rank 0's bytes on every rank (`bytes` replaced elsewhere).
    virtual void broadcast(Bytes &bytes) = 0;

    // Point to point, with sizes both sides know: each outgoing array to its rank and each
    // incoming one filled from its rank (one message each way per peer), then all complete.
    struct Outgoing {
        int rank;
        const double *data;
        std::size_t count;
    };
    struct Incoming {
        int rank;
        double *data;
        std::size_t count;
    };
    virtual void exchange(std::span<const Outgoing> out, std::span<const Incoming> in) = 0;
};

// The transport of the processes this program was started as (mpirun), when there is more
// than one (nullptr otherwise, or when built without MPI).
Transport *process_transport();

} // namespace mdem

namespace mdem {

// The processes' messaging for the life of a program: started (MPI_Init_thread, the main
// thread alone calling MPI) when the program was launched by mpirun, so that
// process_transport() has the processes; ended when destroyed. Without mpirun, or built
// without MPI, it does nothing.
class ProcessGroup {
public:
    ProcessGroup(int &argc, char **&argv);
    ~ProcessGroup();
    ProcessGroup(const ProcessGroup &) = delete;
    ProcessGroup &operator=(const ProcessGroup &) = delete;
    // This process's rank and the number of processes (0 and 1 without MPI).
    static int rank();
    static int size();
    // The processes on this machine (this one among them; 1 without MPI).
    static int node_size();
    // Takes every process down at once, with `code` (a rank that failed).
    [[noreturn]] static void abort(int code);
};

} // namespace mdem
