// Atomic file output and the error type of the io layer. A file is replaced as a whole or
// not at all (temporary beside it, fsync, rename), so a reader never sees a half-written
// result and a crash never destroys the previous version. AtomicFileWriter takes the content
// a piece at a time through a bounded buffer, so that no file is ever held whole in memory;
// write_file_atomic writes one string with it. This file owns the system calls of writing;
// it knows no file formats and must not build any content.
#pragma once

#include "mdem/errors.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mdem {

// Where an encoder puts its bytes, a piece at a time.
class ByteSink {
public:
    virtual ~ByteSink() = default;
    virtual void write(std::string_view bytes) = 0;
};

// Appends the bytes to a string.
class StringSink final : public ByteSink {
public:
    explicit StringSink(std::string &out) : out_(out) {}
    void write(std::string_view bytes) override { out_.append(bytes); }

private:
    std::string &out_;
};

// Writes a file atomically, a piece at a time: to `.<filename>.tmp.<pid>` in the same
// directory through a buffer of buffer_size bytes; commit() flushes, fsyncs and renames it
// over the target. Every failure throws IoError naming the target and the system's reason,
// after removing the temporary file; a writer destroyed without commit() removes it too.
// Either way the target is left as it was.
class AtomicFileWriter final : public ByteSink {
public:
    static constexpr std::size_t buffer_size = std::size_t{1} << 20;

    // Creates the temporary file.
    explicit AtomicFileWriter(std::filesystem::path path);
    AtomicFileWriter(const AtomicFileWriter &) = delete;
    AtomicFileWriter &operator=(const AtomicFileWriter &) = delete;
    ~AtomicFileWriter() override;

    void write(std::string_view bytes) override;
    // Puts the file in place. Nothing can be written after.
    void commit();

    const std::filesystem::path &path() const { return path_; }
    // Bytes given to write() so far.
    std::uint64_t size() const { return size_; }

private:
    // Writes the buffered bytes to the temporary file.
    void flush();
    void write_through(std::string_view bytes);
    // Closes and removes the temporary file, then throws.
    [[noreturn]] void fail(std::string_view what, int err);
    void discard() noexcept;

    std::filesystem::path path_, tmp_;
    int fd_ = -1;
    std::unique_ptr<char[]> buffer_;
    std::size_t used_ = 0;
    std::uint64_t size_ = 0;
};

// Writes content to path atomically with an AtomicFileWriter.
void write_file_atomic(const std::filesystem::path &path, std::string_view content);

} // namespace mdem
