// libFuzzer target for the assembly CSV reader: the bytes are written to a scratch file
// (read_assembly_csv takes a path) and read. An IoError is the expected refusal of bad input;
// anything else escaping, a crash, a sanitizer report or a hang is a bug. What loads must
// also round-trip: assembly_to_csv accepts it, and the text it writes reads back to the same
// disks, bit for bit, and to the same text.
//
// The check is check_assembly_csv_input() below. tests/unit/fuzz_regression_test.cpp
// includes this file with MDEM_FUZZ_NO_ENTRY_POINT defined, so every kept input
// (fuzz/corpus/, fuzz/crashes/) is replayed by the same code in the ordinary g++ test suite.
#include "fuzz_check.hpp"
#include "io/assembly_csv.hpp"
#include "io/atomic_file.hpp"

#include <unistd.h>

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <typeinfo>
#include <vector>

namespace mdem::fuzz {

// One file in the temporary folder for this process, rewritten for every input and removed
// at exit (a crashing run leaves it behind; it is named by the process id).
class CsvScratchFile {
public:
    CsvScratchFile()
        : path_(std::filesystem::temp_directory_path() /
                ("mdem_fuzz_assembly_" + std::to_string(::getpid()) + ".csv")) {}
    CsvScratchFile(const CsvScratchFile &) = delete;
    CsvScratchFile &operator=(const CsvScratchFile &) = delete;
    ~CsvScratchFile() {
        std::error_code ec;
        std::filesystem::remove(path_, ec);
    }

    const std::filesystem::path &path() const { return path_; }

    // Replaces the content of the file with `bytes`; throws std::runtime_error when it cannot
    // (a problem of the machine, not of the reader).
    void write(std::string_view bytes) const {
        std::ofstream out(path_, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out) {
            throw std::runtime_error("cannot write the scratch file " + path_.string());
        }
    }

private:
    std::filesystem::path path_;
};

inline const CsvScratchFile &csv_scratch_file() {
    static const CsvScratchFile file;
    return file;
}

// Whether two columns hold the same doubles, bit for bit (-0 is not 0).
inline bool same_bits(const std::vector<double> &a, const std::vector<double> &b) {
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) {
            return false;
        }
    }
    return true;
}

// The bug shown by one input, or nothing when the reader behaved. An IoError from the input
// is fine; any other exception is a bug and propagates to the caller.
inline std::optional<std::string> check_assembly_csv_input(std::string_view bytes) {
    const CsvScratchFile &file = csv_scratch_file();
    file.write(bytes);
    Assembly first;
    try {
        first = read_assembly_csv(file.path());
    } catch (const IoError &) {
        return std::nullopt;
    }
    std::string written;
    try {
        written = assembly_to_csv(first);
    } catch (const IoError &e) {
        return "assembly_to_csv refuses an assembly that read_assembly_csv accepted: " +
               std::string(e.what());
    }
    file.write(written);
    Assembly second;
    try {
        second = read_assembly_csv(file.path());
    } catch (const IoError &e) {
        return "the text written by assembly_to_csv does not read back: " + std::string(e.what()) +
               "\n--- written:\n" + written;
    }
    if (!same_bits(first.x, second.x) || !same_bits(first.z, second.z) ||
        !same_bits(first.r, second.r) || !same_bits(first.vx, second.vx) ||
        !same_bits(first.vz, second.vz) || !same_bits(first.omega, second.omega)) {
        return "the disks read back from assembly_to_csv's text differ from those read first"
               "\n--- written:\n" +
               written;
    }
    if (const std::string rewritten = assembly_to_csv(second); rewritten != written) {
        return "assembly_to_csv of the disks read back differs from the text they were read "
               "from\n--- first:\n" +
               written + "--- second:\n" + rewritten;
    }
    return std::nullopt;
}

} // namespace mdem::fuzz

#ifndef MDEM_FUZZ_NO_ENTRY_POINT
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    return mdem::fuzz::fuzz_one("fuzz_assembly_csv", mdem::fuzz::check_assembly_csv_input, data,
                                size);
}
#endif
