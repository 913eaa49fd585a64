// Built without MPI: one process, no transport (parallel/transport.hpp).
#include "parallel/transport.hpp"

#include <cstdlib>

namespace mdem {

ProcessGroup::ProcessGroup(int &, char **&) {}
ProcessGroup::~ProcessGroup() = default;
int ProcessGroup::rank() {
    return 0;
}
int ProcessGroup::size() {
    return 1;
}
int ProcessGroup::node_size() {
    return 1;
}
void ProcessGroup::abort(int code) {
    std::exit(code);
}
Transport *process_transport() {
    return nullptr;
}

} // namespace mdem
