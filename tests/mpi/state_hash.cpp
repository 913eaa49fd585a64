// mdem_state_hash CHECKPOINT: prints the golden hash (support/state_hash.hpp) of the state in
// a run's checkpoint, for the tests that compare runs of other programs (mpirun) with
// tests/regression/golden_hashes.txt.
#include "support/state_hash.hpp"
#include "io/checkpoint.hpp"
#include "mdem/version.hpp"

#include <cstdio>
#include <exception>

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: mdem_state_hash CHECKPOINT\n");
        return 2;
    }
    try {
        const mdem::Checkpoint c = mdem::load_checkpoint(argv[1], mdem::version);
        std::printf("%llx\n", static_cast<unsigned long long>(
                                  mdem::hash_state(c.world.particles, c.world.bonds)));
    } catch (const std::exception &e) {
        std::fprintf(stderr, "mdem_state_hash: %s\n", e.what());
        return 1;
    }
    return 0;
}
