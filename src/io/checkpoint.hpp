// Checkpoints: a world's whole state (WorldState) and an opaque blob of the caller's own
// (the recorder's logs so far) in one binary file: magic, format version, the writing
// program's version, payload length, payload, FNV-1a checksum. Written atomically; a file
// from another format or version, truncated or corrupted, is refused with CheckpointError.
#pragma once

#include "core/world.hpp"
#include "io/atomic_file.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace mdem {

class CheckpointError : public IoError {
public:
    using IoError::IoError;
};

inline constexpr std::uint32_t checkpoint_format = 2;

struct Checkpoint {
    WorldState world;
    std::string extra;   // the caller's own state, stored as given
    std::string version; // of the program that wrote it
};

// `version` identifies the program; load_checkpoint refuses a different one.
void save_checkpoint(const std::filesystem::path &path, const WorldState &world,
                     const std::string &extra, const std::string &version);
Checkpoint load_checkpoint(const std::filesystem::path &path, const std::string &version);

// Little-endian binary encoding of plain values, used for checkpoints and their blobs.
class ByteWriter {
public:
    template <class T> void put(const T &v) {
        static_assert(std::is_trivially_copyable_v<T>);
        out_.append(reinterpret_cast<const char *>(&v), sizeof v);
    }
    template <class T> void put_vector(const std::vector<T> &v) {
        put<std::uint64_t>(v.size());
        if (!v.empty())
            out_.append(reinterpret_cast<const char *>(v.data()), v.size() * sizeof(T));
    }
    void put_string(const std::string &s) {
        put<std::uint64_t>(s.size());
        out_ += s;
    }
    const std::string &bytes() const { return out_; }

private:
    std::string out_;
};

// Reads what ByteWriter wrote; throws CheckpointError (naming `source`) past the end.
class ByteReader {
public:
    ByteReader(std::string_view bytes, std::string source)
        : in_(bytes), source_(std::move(source)) {}
    template <class T> T get() {
        static_assert(std::is_trivially_copyable_v<T>);
        T v;
        std::memcpy(&v, take(sizeof v), sizeof v);
        return v;
    }
    template <class T> std::vector<T> get_vector() {
        const auto n = get<std::uint64_t>();
        if (n > (in_.size() - pos_) / std::max<std::size_t>(sizeof(T), 1))
            fail("a list longer than the data");
        std::vector<T> v(static_cast<std::size_t>(n));
        if (n)
            std::memcpy(v.data(), take(v.size() * sizeof(T)), v.size() * sizeof(T));
        return v;
    }
    std::string get_string() {
        const auto n = get<std::uint64_t>();
        if (n > in_.size() - pos_)
            fail("a string longer than the data");
        return std::string(take(static_cast<std::size_t>(n)), static_cast<std::size_t>(n));
    }
    bool at_end() const { return pos_ == in_.size(); }
    [[noreturn]] void fail(const std::string &what) const {
        throw CheckpointError(source_ + ": corrupted checkpoint: " + what);
    }

private:
    const char *take(std::size_t n) {
        if (n > in_.size() - pos_)
            fail("it ends early");
        const char *p = in_.data() + pos_;
        pos_ += n;
        return p;
    }
    std::string_view in_;
    std::size_t pos_ = 0;
    std::string source_;
};

} // namespace mdem
