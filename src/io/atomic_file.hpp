// Atomic file output and the error type of the io layer. write_file_atomic replaces a file
// as a whole or not at all (temporary beside it, fsync, rename), so a reader never sees a
// half-written result and a crash never destroys the previous version. This file owns the
// system calls of writing; it knows no file formats and must not build any content.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string_view>

namespace mdem {

// Every failure of the io layer (a file that cannot be read, written or parsed). The
// message names the file and says what went wrong.
class IoError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Writes content to path atomically: to `.<filename>.tmp.<pid>` in the same directory,
// flushed and fsynced, then renamed over path. Throws IoError (naming path and the system's
// reason) on any failure, after removing the temporary file.
void write_file_atomic(const std::filesystem::path &path, std::string_view content);

} // namespace mdem
