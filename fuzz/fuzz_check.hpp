// What the fuzz targets and their replay test share: running one reader's check on one input
// so that any exception that escapes it is reported as the bug it is, and the entry point
// that aborts on a bug so that libFuzzer keeps the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <string_view>
#include <typeinfo>

namespace mdem::fuzz {

// The check's verdict on `input`: nothing when the reader behaved, else what went wrong.
template <class Check>
std::optional<std::string> guarded(const Check &check, std::string_view input) {
    try {
        return check(input);
    } catch (const std::exception &e) {
        return std::string("unexpected exception ") + typeid(e).name() + ": " + e.what();
    } catch (...) {
        return std::string("unexpected exception of a type not derived from std::exception");
    }
}

// The body of LLVMFuzzerTestOneInput for a target named `target`.
template <class Check>
int fuzz_one(const char *target, const Check &check, const std::uint8_t *data, std::size_t size) {
    const auto bug = guarded(check, std::string_view(reinterpret_cast<const char *>(data), size));
    if (bug) {
        std::fprintf(stderr, "%s: %s\n", target, bug->c_str());
        std::abort();
    }
    return 0;
}

} // namespace mdem::fuzz
