// Fuzz harness: the tev client's inputs (endpoint text, image and channel names, rectangle,
// pixels) through parse_tev_endpoint and the two packet encoders; every packet is parsed back
// as tev reads it and must say what was encoded.
#include <cstring>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include "fuzz_harnesses.h"
#include "fuzz_util.h"
#include "ipc/tev_client.h"

namespace tessera::fuzz {

namespace {

/// Reads a packet the way tev does: little-endian integers, NUL-terminated strings.
class PacketReader {
  public:
    explicit PacketReader(const std::string& b) : b_(b) {}
    uint32_t u32() {
        need(4);
        uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= uint32_t(uint8_t(b_[pos_ + size_t(i)])) << (8 * i);
        pos_ += 4;
        return v;
    }
    int64_t i64() {
        need(8);
        uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= uint64_t(uint8_t(b_[pos_ + size_t(i)])) << (8 * i);
        pos_ += 8;
        return int64_t(v);
    }
    uint8_t u8() {
        need(1);
        return uint8_t(b_[pos_++]);
    }
    std::string str() {
        const size_t z = b_.find('\0', pos_);
        if (z == std::string::npos) fail("tev: unterminated string in a packet");
        std::string s = b_.substr(pos_, z - pos_);
        pos_ = z + 1;
        return s;
    }
    float f32() {
        const uint32_t u = u32();
        float f;
        std::memcpy(&f, &u, 4);
        return f;
    }
    size_t pos() const { return pos_; }

  private:
    void need(size_t n) {
        if (b_.size() - pos_ < n) fail("tev: packet shorter than its fields");
    }
    const std::string& b_;
    size_t pos_ = 0;
};

void expect(bool ok, const char* what) {
    if (!ok) fail(std::string("tev: ") + what);
}

}  // namespace

int fuzz_tev(const uint8_t* data, size_t size) {
    ByteReader in(data, size);
    try {
        const std::string ep = in.str(40);
        try {
            const TevEndpoint e = parse_tev_endpoint(ep);
            expect(!e.host.empty() && e.port >= 1, "endpoint without host or port");
        } catch (const std::invalid_argument&) {
        }

        // Names without NUL bytes: the callers' names (the output path from argv, the film
        // layout's channel names) cannot hold one, and tev's strings end at the first.
        auto name = [&in](size_t max) {
            std::string s = in.str(max);
            for (char& ch : s) ch = ch == '\0' ? '_' : ch;
            return s;
        };
        const std::string image = name(40);
        std::vector<std::string> channels(in.u8() % 6);
        for (auto& c : channels) c = name(12);
        const int x = in.i32() % 5000, y = in.i32() % 5000;
        const int w = int(in.u8() % 9) - 1, h = int(in.u8() % 9) - 1;
        const int width = in.i32(), height = in.i32();
        std::vector<float> px;
        const size_t count = w >= 0 && h >= 0 ? size_t(w) * size_t(h) * channels.size() : 0;
        const bool mismatch = in.u8() % 8 == 0;
        for (size_t i = 0; i < count + (mismatch ? 1 : 0); ++i) px.push_back(in.f32());

        const std::string c = encode_tev_create_image(image, width, height, channels);
        PacketReader pc(c);
        expect(pc.u32() == c.size(), "CreateImage length prefix is not the packet size");
        expect(pc.u8() == kTevCreateImage, "CreateImage type byte");
        pc.u8();
        expect(pc.str() == image, "CreateImage image name reads back differently");
        expect(int32_t(pc.u32()) == width && int32_t(pc.u32()) == height, "CreateImage size");
        expect(pc.u32() == channels.size(), "CreateImage channel count");
        for (const auto& ch : channels) expect(pc.str() == ch, "CreateImage channel name");
        expect(pc.pos() == c.size(), "CreateImage has trailing bytes");

        std::string u;
        try {
            u = encode_tev_update_image(image, channels, x, y, w, h, px);
        } catch (const std::invalid_argument&) {
            expect(mismatch || w < 0 || h < 0, "UpdateImage refused matching pixel data");
            return 0;
        }
        expect(!mismatch && w >= 0 && h >= 0, "UpdateImage took mismatched pixel data");
        PacketReader pu(u);
        expect(pu.u32() == u.size(), "UpdateImage length prefix is not the packet size");
        expect(pu.u8() == kTevUpdateImageV3, "UpdateImage type byte");
        pu.u8();
        expect(pu.str() == image, "UpdateImage image name reads back differently");
        expect(pu.u32() == channels.size(), "UpdateImage channel count");
        for (const auto& ch : channels) expect(pu.str() == ch, "UpdateImage channel name");
        expect(int32_t(pu.u32()) == x && int32_t(pu.u32()) == y, "UpdateImage position");
        expect(int32_t(pu.u32()) == w && int32_t(pu.u32()) == h, "UpdateImage size");
        const size_t n = channels.size();
        for (size_t i = 0; i < n; ++i) expect(pu.i64() == int64_t(i), "UpdateImage offset");
        for (size_t i = 0; i < n; ++i) expect(pu.i64() == int64_t(n), "UpdateImage stride");
        for (size_t i = 0; i < count; ++i) {
            const float f = pu.f32();
            expect(std::memcmp(&f, &px[i], 4) == 0, "UpdateImage pixel value");
        }
        expect(pu.pos() == u.size(), "UpdateImage has trailing bytes");
    } catch (const std::exception& e) {
        fail(std::string("tev: ") + typeid(e).name() + ": " + e.what());
    }
    return 0;
}

}  // namespace tessera::fuzz
