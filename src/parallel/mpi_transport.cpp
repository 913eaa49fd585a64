// Transport on MPI (parallel/transport.hpp): the processes started by mpirun.
#include "parallel/transport.hpp"

#include <mpi.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>

namespace mdem {

namespace {

// Large buffers go in messages of at most 1 GiB (MPI counts are ints).
constexpr std::size_t max_message = std::size_t{1} << 30;

void check(int rc, const char *what) {
    if (rc != MPI_SUCCESS)
        throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

class MpiTransport final : public Transport {
public:
    MpiTransport() {
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
    int rank() const override { return rank_; }
    int size() const override { return size_; }

    bool any(bool here) override {
        int v = here ? 1 : 0, out = 0;
        check(MPI_Allreduce(&v, &out, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD), "a reduction");
        return out != 0;
    }
    double max(double here) override {
        double out = 0.0;
        check(MPI_Allreduce(&here, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD), "a reduction");
        return out;
    }
    double min(double here) override {
        double out = 0.0;
        check(MPI_Allreduce(&here, &out, 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD), "a reduction");
        return out;
    }
    void sum(std::span<std::uint64_t> values) override {
        check(MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()),
                            MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD),
              "a reduction");
    }

    std::vector<Bytes> all_to_all(std::vector<Bytes> to) override {
        const auto n = static_cast<std::size_t>(size_);
        std::vector<std::uint64_t> out_sizes(n), in_sizes(n);
        for (std::size_t r = 0; r < n; ++r)
            out_sizes[r] = to[r].size();
        check(MPI_Alltoall(out_sizes.data(), 1, MPI_UINT64_T, in_sizes.data(), 1, MPI_UINT64_T,
                           MPI_COMM_WORLD),
              "an all-to-all");
        std::vector<Bytes> from(n);
        std::vector<MPI_Request> reqs;
        // Messages only between ranks that have something for each other (most pairs of
        // slabs are not neighbours).
        for (std::size_t r = 0; r < n; ++r) {
            if (static_cast<int>(r) == rank_ || in_sizes[r] == 0)
                continue;
            from[r].resize(in_sizes[r]);
            post(from[r].data(), from[r].size(), static_cast<int>(r), true, reqs);
        }
        for (std::size_t r = 0; r < n; ++r)
            if (static_cast<int>(r) != rank_ && !to[r].empty())
                post(to[r].data(), to[r].size(), static_cast<int>(r), false, reqs);
        wait(reqs);
        from[static_cast<std::size_t>(rank_)] = std::move(to[static_cast<std::size_t>(rank_)]);
        return from;
    }

    void gather(const Bytes &mine, std::vector<Bytes> &all) override {
        std::uint64_t size = mine.size();
        std::vector<std::uint64_t> sizes(static_cast<std::size_t>(size_));
        check(MPI_Gather(&size, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, 0, MPI_COMM_WORLD),
              "a gather");
        std::vector<MPI_Request> reqs;
        if (rank_ == 0) {
            all.resize(static_cast<std::size_t>(size_));
            for (int r = 1; r < size_; ++r) {
                auto &b = all[static_cast<std::size_t>(r)];
                b.resize(sizes[static_cast<std::size_t>(r)]);
                post(b.data(), b.size(), r, true, reqs);
            }
            wait(reqs);
            all[0].assign(mine.begin(), mine.end());
        } else {
            all.clear();
            post(const_cast<char *>(mine.data()), mine.size(), 0, false, reqs);
            wait(reqs);
        }
    }

    void broadcast(Bytes &bytes) override {
        std::uint64_t size = bytes.size();
        check(MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "a broadcast");
        bytes.resize(size);
        for (std::size_t at = 0; at < size; at += max_message)
            check(MPI_Bcast(bytes.data() + at, static_cast<int>(std::min(max_message, size - at)),
                            MPI_BYTE, 0, MPI_COMM_WORLD),
                  "a broadcast");
    }

    void exchange(std::span<const Outgoing> out, std::span<const Incoming> in) override {
        reqs_.clear();
        for (const Incoming &m : in)
            post(m.data, m.count * sizeof(double), m.rank, true, reqs_);
        for (const Outgoing &m : out)
            post(const_cast<double *>(m.data), m.count * sizeof(double), m.rank, false, reqs_);
        wait(reqs_);
    }

private:
    // A buffer sent or received in messages of at most max_message bytes (tag: its piece).
    static void post(void *data, std::size_t bytes, int peer, bool receive,
                     std::vector<MPI_Request> &reqs) {
        auto *b = static_cast<char *>(data);
        int tag = 0;
        for (std::size_t at = 0; at < bytes || (at == 0 && bytes == 0); at += max_message) {
            const auto count = static_cast<int>(std::min(max_message, bytes - at));
            MPI_Request r;
            if (receive)
                check(MPI_Irecv(b + at, count, MPI_BYTE, peer, tag++, MPI_COMM_WORLD, &r),
                      "a receive");
            else
                check(MPI_Isend(b + at, count, MPI_BYTE, peer, tag++, MPI_COMM_WORLD, &r),
                      "a send");
            reqs.push_back(r);
            if (bytes == 0)
                break;
        }
    }
    static void wait(std::vector<MPI_Request> &reqs) {
        check(MPI_Waitall(static_cast<int>(reqs.size()), reqs.data(), MPI_STATUSES_IGNORE),
              "a wait");
        reqs.clear();
    }

    int rank_ = 0, size_ = 1;
    std::vector<MPI_Request> reqs_;
};

std::unique_ptr<MpiTransport> g_transport;
bool g_started = false;
int g_node_size = 1;

// Started by an MPI launcher: OpenMPI's mpirun, or a PMI/PMIx one.
bool launched_by_mpirun() {
    for (const char *v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
        if (std::getenv(v))
            return true;
    return false;
}

} // namespace

ProcessGroup::ProcessGroup(int &argc, char **&argv) {
    if (!launched_by_mpirun())
        return;
    int provided = 0;
    check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    g_started = true;
    if (provided < MPI_THREAD_FUNNELED)
        throw std::runtime_error("MPI: this MPI library does not allow threads (funneled)");
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size > 1)
        g_transport = std::make_unique<MpiTransport>();
    MPI_Comm node;
    check(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node),
          "MPI_Comm_split_type");
    MPI_Comm_size(node, &g_node_size);
    MPI_Comm_free(&node);
}

ProcessGroup::~ProcessGroup() {
    if (!g_started)
        return;
    g_transport.reset();
    MPI_Finalize();
    g_started = false;
}

int ProcessGroup::rank() {
    return g_transport ? g_transport->rank() : 0;
}
int ProcessGroup::size() {
    return g_transport ? g_transport->size() : 1;
}
int ProcessGroup::node_size() {
    return g_node_size;
}

void ProcessGroup::abort(int code) {
    if (g_started)
        MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);
}

// A program that started MPI itself (a host embedding the library) has its processes too.
Transport *process_transport() {
    if (!g_transport && !g_started) {
        int started = 0, finished = 0;
        MPI_Initialized(&started);
        MPI_Finalized(&finished);
        int size = 1;
        if (started && !finished)
            MPI_Comm_size(MPI_COMM_WORLD, &size);
        if (size > 1)
            g_transport = std::make_unique<MpiTransport>();
    }
    return g_transport.get();
}

} // namespace mdem
