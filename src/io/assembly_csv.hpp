// The assembly CSV format: one disk per line, columns x,z,r (required) and vx,vz,omega
// (optional, zero when absent), SI units, numbers in shortest round-trip form so that a
// written-then-read assembly is bit-identical. This file owns the text format and its
// validation; it must not touch the file system for writing (callers give a sink, such as
// an AtomicFileWriter, or take the text) nor decide which disks a scenario keeps.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/particle_store.hpp"
#include "io/atomic_file.hpp"
#include "mdem/assembly.hpp"

namespace mdem {

// Files larger than this are refused by read_assembly_csv.
inline constexpr std::uintmax_t max_assembly_csv_bytes = std::uintmax_t{512} << 20;

// Header `x,z,r,vx,vz,omega` and one line per disk. Throws IoError if a value is not
// finite or r is not positive (such a file could not be read back), std::invalid_argument
// if the columns of a differ in length.
std::string assembly_to_csv(const Assembly &a);
// The same text into a sink, a line at a time (on an error, part of it may have been given).
void write_assembly_csv(ByteSink &out, const Assembly &a);
// The text of assembly_from_store(p), written straight from the store.
void write_assembly_csv(ByteSink &out, const ParticleStore &p);

// Reads an assembly CSV file. The first line that is neither blank nor a `#` comment is the
// header: columns x,z,r required, vx,vz,omega optional, in any order, each at most once;
// spaces around fields are allowed. Every error throws IoError with the message
// `<path>:<line>: <problem>`; line 0 stands for the file as a whole (cannot be opened,
// larger than max_assembly_csv_bytes). Two disks with the same centre (x, z), such as a line
// copied twice, are refused: the message is at the later line and names the earlier one.
Assembly read_assembly_csv(const std::filesystem::path &path);

// The disks of p that are active and not fixed, with their current state, in the order of
// their ids (the order of the assembly a world was built from, whatever its storage order).
Assembly assembly_from_store(const ParticleStore &p);

} // namespace mdem
