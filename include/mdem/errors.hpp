// What mdem throws. Every message is whole and meant for the user: it names the file (or the
// `--set` pair, or the key) and says what is wrong, e.g.
// "cliff.toml: contact.kn: must be > 0 (got -5)". The command line prints what() and exits 2
// for ScenarioError, BuildError and CheckpointError (bad input), 1 for other IoErrors.
#pragma once

#include <stdexcept>

namespace mdem {

// A scenario that cannot be read: a bad file, key or value.
class ScenarioError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A scenario that cannot be built: a packing that does not fit or does not settle, an unstable
// time step.
class BuildError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A file that cannot be read, written or parsed.
class IoError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A checkpoint that cannot be read back: another format, another build, damaged.
class CheckpointError : public IoError {
public:
    using IoError::IoError;
};

} // namespace mdem
