// Helpers of the fuzz harnesses: a byte reader that never fails (missing bytes read as zero)
// and files in a private temporary directory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>

namespace tessera::fuzz {

/// The process's temporary directory (created on first use, removed at exit).
const std::filesystem::path& temp_dir();
/// Writes `size` bytes to temp_dir()/name (replacing it); returns the path.
std::string write_temp_file(const std::string& name, const void* data, size_t size);

/// Consumes fuzz input front to back; past the end every read yields zeros / empty strings.
class ByteReader {
  public:
    ByteReader(const uint8_t* data, size_t size) : p_(data), n_(size) {}
    size_t remaining() const { return n_; }
    uint8_t u8() {
        if (n_ == 0) return 0;
        --n_;
        return *p_++;
    }
    uint32_t u32() {
        uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= uint32_t(u8()) << (8 * i);
        return v;
    }
    int32_t i32() { return int32_t(u32()); }
    float f32() {
        const uint32_t b = u32();
        float f;
        std::memcpy(&f, &b, 4);
        return f;
    }
    /// A string of u8() % (max + 1) bytes (fewer at the end of the input).
    std::string str(size_t max) {
        size_t len = u8() % (max + 1);
        if (len > n_) len = n_;
        std::string s(reinterpret_cast<const char*>(p_), len);
        p_ += len;
        n_ -= len;
        return s;
    }
    /// Everything left.
    std::string rest() {
        std::string s(reinterpret_cast<const char*>(p_), n_);
        p_ += n_;
        n_ = 0;
        return s;
    }

  private:
    const uint8_t* p_;
    size_t n_;
};

}  // namespace tessera::fuzz
