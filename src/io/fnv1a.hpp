// FNV-1a, 64 bits: a checksum of bytes (checkpoints' payloads, the benchmark strip's recipe).
#pragma once

#include <cstdint>
#include <string_view>

namespace mdem {

// FNV-1a over the bytes given so far.
class Fnv1a {
public:
    void add(std::string_view s) {
        std::uint64_t h = h_;
        for (const char c : s) {
            h ^= static_cast<unsigned char>(c);
            h *= 1099511628211ULL;
        }
        h_ = h;
    }
    std::uint64_t value() const { return h_; }

private:
    std::uint64_t h_ = 1469598103934665603ULL;
};

} // namespace mdem
