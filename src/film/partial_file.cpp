// Binary partial files (format in partial_file.h): streaming little-endian writer and a reader
// that validates every size before allocating, and the exact merge of partials.
#include "film/partial_file.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace tessera {

namespace {

constexpr char kMagic[8] = {'T', 'S', 'R', 'P', 'A', 'R', 'T', '1'};
constexpr uint64_t kMaxString = uint64_t(1) << 30;
constexpr int kMaxSide = 1 << 20;

/// The file checksum over every byte before it: XXH3-64 (libxxhash, header-only) in version 2;
/// FNV-1a in version 1, which is still read. FNV-1a is one multiply per byte in a dependency
/// chain (~170 MB/s, slower than the page cache, and most of a merge's time). Until the version
/// field is read both run; `select` keeps the version's one.
class Checksum {
  public:
    Checksum() { XXH3_64bits_reset(&xxh_); }
    void select(uint32_t version) {
        fnv_on_ = version == 1;
        xxh_on_ = !fnv_on_;
    }
    void update(const void* p, size_t n) {
        if (xxh_on_) XXH3_64bits_update(&xxh_, p, n);
        if (fnv_on_) {
            const auto* b = static_cast<const unsigned char*>(p);
            for (size_t i = 0; i < n; ++i) fnv_ = (fnv_ ^ b[i]) * 1099511628211ull;
        }
    }
    uint64_t value() const { return xxh_on_ ? XXH3_64bits_digest(&xxh_) : fnv_; }

  private:
    XXH3_state_t xxh_;
    uint64_t fnv_ = 14695981039346656037ull;
    bool xxh_on_ = true, fnv_on_ = true;
};

/// Little-endian int64 sums <-> bytes, in place (a no-op on little-endian hosts).
void to_from_little_endian(int64_t* v, size_t n) {
    if constexpr (std::endian::native == std::endian::big) {
        for (size_t i = 0; i < n; ++i) {
            uint64_t u = uint64_t(v[i]), r = 0;
            for (int k = 0; k < 8; ++k) r |= ((u >> (8 * k)) & 0xff) << (8 * (7 - k));
            v[i] = int64_t(r);
        }
    }
}

/// Sums move in chunks of this many values: large enough for the checksum and the stream to run
/// at memory speed, small enough that a big-endian host's copy stays small.
constexpr size_t kSumChunk = size_t(1) << 17;

class Writer {
  public:
    explicit Writer(const std::string& path) : out_(path, std::ios::binary | std::ios::trunc) {
        hash_.select(kPartialVersion);
    }
    bool ok() const { return bool(out_); }
    void raw(const void* p, size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        hash_.update(b, n);
        out_.write(reinterpret_cast<const char*>(b), std::streamsize(n));
    }
    void u64(uint64_t v) {
        unsigned char b[8];
        for (int i = 0; i < 8; ++i) b[i] = uint8_t(v >> (8 * i));
        raw(b, 8);
    }
    void u32(uint32_t v) {
        unsigned char b[4];
        for (int i = 0; i < 4; ++i) b[i] = uint8_t(v >> (8 * i));
        raw(b, 4);
    }
    void i32(int32_t v) { u32(uint32_t(v)); }
    void f32(float v) {
        uint32_t bits;
        std::memcpy(&bits, &v, 4);
        u32(bits);
    }
    void str(const std::string& s) {
        u64(s.size());
        raw(s.data(), s.size());
    }
    void i64s(const std::vector<int64_t>& v) {
        std::vector<int64_t> chunk;
        for (size_t done = 0; done < v.size(); done += kSumChunk) {
            const size_t n = std::min(kSumChunk, v.size() - done);
            const int64_t* p = v.data() + done;
            if constexpr (std::endian::native == std::endian::big) {
                chunk.assign(p, p + n);
                to_from_little_endian(chunk.data(), n);
                p = chunk.data();
            }
            raw(p, n * 8);
        }
    }
    uint64_t hash() const { return hash_.value(); }
    void close() { out_.close(); }

  private:
    std::ofstream out_;
    Checksum hash_;
};

class Reader {
  public:
    Reader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
        if (!in_) fail("cannot open");
        std::error_code ec;
        size_ = std::filesystem::file_size(path, ec);
        if (ec) fail("cannot determine the file size");
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw std::runtime_error("partial file '" + path_ + "': " + what);
    }
    void raw(void* p, size_t n, const char* what) {
        if (n > size_ - pos_) fail(std::string("truncated (reading ") + what + ")");
        in_.read(static_cast<char*>(p), std::streamsize(n));
        if (!in_) fail(std::string("read error (reading ") + what + ")");
        hash_.update(p, n);
        pos_ += n;
    }
    uint64_t u64(const char* what) {
        unsigned char b[8];
        raw(b, 8, what);
        uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= uint64_t(b[i]) << (8 * i);
        return v;
    }
    uint32_t u32(const char* what) {
        unsigned char b[4];
        raw(b, 4, what);
        uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= uint32_t(b[i]) << (8 * i);
        return v;
    }
    int32_t i32(const char* what) { return int32_t(u32(what)); }
    float f32(const char* what) {
        const uint32_t bits = u32(what);
        float v;
        std::memcpy(&v, &bits, 4);
        return v;
    }
    std::string str(const char* what, uint64_t max = kMaxString) {
        const uint64_t n = u64(what);
        if (n > max || n > size_ - pos_) fail(std::string("bad length of ") + what);
        std::string s(n, '\0');
        raw(s.data(), n, what);
        return s;
    }
    void i64s(std::vector<int64_t>& v) {
        if (uint64_t(v.size()) * 8 > size_ - pos_) fail("truncated (reading the sums)");
        for (size_t done = 0; done < v.size(); done += kSumChunk) {
            const size_t n = std::min(kSumChunk, v.size() - done);
            raw(v.data() + done, n * 8, "the sums");
            to_from_little_endian(v.data() + done, n);
        }
    }
    void select_checksum(uint32_t version) { hash_.select(version); }
    uint64_t hash() const { return hash_.value(); }
    uint64_t remaining() const { return size_ - pos_; }

  private:
    std::string path_;
    std::ifstream in_;
    uint64_t size_ = 0, pos_ = 0;
    Checksum hash_;
};

std::string range_text(uint64_t a, uint64_t b) {
    return std::to_string(a) + ":" + std::to_string(b);
}

}  // namespace

void write_partial(const std::string& path, const Film& film, const PartialInfo& info) {
    const std::string tmp = path + ".tmp";
    const FilmLayout& l = film.layout();
    const IntRect& r = film.region();
    {
        Writer w(tmp);
        if (!w.ok()) throw std::runtime_error("cannot write partial file '" + path + "'");
        w.raw(kMagic, 8);
        w.u32(kPartialVersion);
        w.u32(l.mode == FilmLayout::Mode::kSpectral ? 0 : 1);
        w.i32(l.bands);
        w.f32(l.lambda_min);
        w.f32(l.lambda_max);
        w.str(l.preset);
        w.i32(film.width());
        w.i32(film.height());
        for (int v : {r.x0, r.y0, r.x1, r.y1}) w.i32(v);
        w.i32(film.accum().channels());
        w.u64(film.accum().overflows());
        w.str(info.scene_hash);
        w.u64(info.seed);
        w.str(info.filter);
        w.str(info.integrator);
        w.u64(info.sample_begin);
        w.u64(info.sample_end);
        w.u64(info.spp);
        w.u64(film.metadata().size());
        for (const auto& [k, v] : film.metadata()) {
            w.str(k);
            w.str(v);
        }
        w.str(info.extra);
        w.u64(film.accum().data().size());
        w.i64s(film.accum().data());
        w.str(info.adaptive);
        w.str(film.pixel_stats().empty() ? std::string() : film.pixel_stats().to_bytes());
        w.u64(w.hash());
        w.close();
        if (!w.ok()) {
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            throw std::runtime_error("cannot write partial file '" + path + "': write failed");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw std::runtime_error("cannot write partial file '" + path + "': rename failed");
    }
}

namespace {

/// True when `film` has exactly the layout, size and region read from a file.
bool same_shape(const Film& film, const FilmLayout& l, int width, int height, const IntRect& region) {
    const FilmLayout& f = film.layout();
    return f.mode == l.mode && f.bands == l.bands && f.lambda_min == l.lambda_min &&
           f.lambda_max == l.lambda_max && f.preset == l.preset && film.width() == width &&
           film.height() == height && film.region() == region;
}

}  // namespace

PartialFile read_partial(const std::string& path) {
    std::optional<PartialFile> p;
    read_partial_into(path, p);
    return std::move(*p);
}

void read_partial_into(const std::string& path, std::optional<PartialFile>& into) {
    Reader rd(path);
    char magic[8];
    rd.raw(magic, 8, "the magic");
    if (std::memcmp(magic, kMagic, 8) != 0) rd.fail("not a Tessera partial file (bad magic)");
    const uint32_t version = rd.u32("the version");
    if (version < 1 || version > kPartialVersion)
        rd.fail("unsupported version " + std::to_string(version) + " (this Tessera reads 1 to " +
                std::to_string(kPartialVersion) + "; a newer Tessera wrote it?)");
    rd.select_checksum(version);

    const uint32_t mode = rd.u32("the layout");
    const int32_t bands = rd.i32("the layout");
    const float lmin = rd.f32("the layout"), lmax = rd.f32("the layout");
    const std::string preset = rd.str("the preset");
    FilmLayout layout;
    try {
        if (mode == 0) {
            layout = FilmLayout::custom(bands, lmin, lmax);
            layout.preset = preset;
        } else if (mode == 1) {
            layout = FilmLayout::aov();
        } else {
            rd.fail("bad layout mode " + std::to_string(mode));
        }
    } catch (const std::invalid_argument& e) {
        rd.fail(std::string("bad layout: ") + e.what());
    }

    const int32_t width = rd.i32("the size"), height = rd.i32("the size");
    if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide)
        rd.fail("bad image size " + std::to_string(width) + "x" + std::to_string(height));
    IntRect region;
    region.x0 = rd.i32("the region");
    region.y0 = rd.i32("the region");
    region.x1 = rd.i32("the region");
    region.y1 = rd.i32("the region");
    if (region.empty() || region.intersect({0, 0, width, height}) != region)
        rd.fail("region is empty or outside the image");
    const int32_t channels = rd.i32("the channel count");
    if (channels != layout.channels())
        rd.fail("channel count " + std::to_string(channels) + " does not match the layout (" +
                std::to_string(layout.channels()) + ")");
    // The sums come last, 8 bytes each: a size the file cannot hold is refused before the film
    // is allocated (2^20 × 2^20 × channels would ask for terabytes).
    const uint64_t n_sums = uint64_t(region.width()) * uint64_t(region.height()) * uint64_t(channels);
    if (n_sums > rd.remaining() / 8)
        rd.fail("truncated: region " + std::to_string(region.width()) + "x" +
                std::to_string(region.height()) + " x " + std::to_string(channels) +
                " channels needs " + std::to_string(n_sums * 8) + " bytes of sums, the file has " +
                std::to_string(rd.remaining()) + " left");
    const uint64_t overflows = rd.u64("the overflow count");

    PartialInfo info;
    info.scene_hash = rd.str("the scene hash");
    info.seed = rd.u64("the seed");
    info.filter = rd.str("the filter");
    info.integrator = rd.str("the integrator");
    info.sample_begin = rd.u64("the sample range");
    info.sample_end = rd.u64("the sample range");
    info.spp = rd.u64("spp");

    if (into && same_shape(into->film, layout, width, height, region)) {
        into->info = info;  // the same film again: keep its memory; every sum is read over
        into->film.metadata().clear();
        into->film.accum().reset_overflows();
    } else {
        into.emplace(PartialFile{info, Film(layout, width, height, region)});
    }
    PartialFile& pf = *into;
    const uint64_t n_meta = rd.u64("the metadata count");
    if (n_meta > rd.remaining() / 16) rd.fail("bad metadata count");
    for (uint64_t i = 0; i < n_meta; ++i) {
        std::string k = rd.str("a metadata key");
        pf.film.metadata()[k] = rd.str("a metadata value");
    }
    pf.info.extra = rd.str("the extra blob");

    const uint64_t n = rd.u64("the sum count");
    if (n != pf.film.accum().data().size())
        rd.fail("sum count " + std::to_string(n) + " does not match region × channels (" +
                std::to_string(pf.film.accum().data().size()) + ")");
    rd.i64s(pf.film.accum().data());
    pf.film.accum().add_overflows(overflows);
    pf.film.pixel_stats() = PixelStatsBuffer();
    pf.info.adaptive.clear();
    if (version >= 3) {
        pf.info.adaptive = rd.str("the adaptive rule");
        const std::string stats = rd.str("the adaptive statistics", rd.remaining());
        // A rule without statistics: a checkpoint written before the first window merged.
        if (pf.info.adaptive.empty() && !stats.empty())
            rd.fail("adaptive statistics without an adaptive rule");
        if (!stats.empty()) {
            try {
                pf.film.pixel_stats() = PixelStatsBuffer::from_bytes(stats);
            } catch (const std::invalid_argument& e) {
                rd.fail(e.what());
            }
            if (!(pf.film.pixel_stats().rect().intersect(pf.film.region()) == pf.film.region()))
                rd.fail("the adaptive statistics do not cover the region");
        }
    }
    const uint64_t expect = rd.hash();
    const uint64_t stored = rd.u64("the checksum");
    if (stored != expect) rd.fail("checksum mismatch (file corrupted)");
    if (rd.remaining() != 0) rd.fail("trailing bytes after the checksum");
}

PartialFile merge_partial_files(const std::vector<PartialFile>& parts) {
    if (parts.empty()) throw std::runtime_error("merge: no partial files given");
    for (size_t i = 0; i < parts.size(); ++i) {
        // A checkpoint's windows may hold different sample counts, so it is no sample range.
        if (parts[i].info.extra.rfind("tessera-checkpoint", 0) == 0) {
            throw std::runtime_error("merge: partial " + std::to_string(i) +
                                     " is a render checkpoint; continue it with `tessera render "
                                     "--resume` instead");
        }
        if (!parts[i].info.adaptive.empty())
            throw std::runtime_error("merge: partial " + std::to_string(i) +
                                     " is an adaptive render's; adaptive renders split by region, "
                                     "not by sample range (tessera merge --regions)");
    }
    const PartialFile& a = parts.front();
    const FilmLayout& la = a.film.layout();
    for (size_t i = 1; i < parts.size(); ++i) {
        const PartialFile& b = parts[i];
        const FilmLayout& lb = b.film.layout();
        auto bad = [i](const std::string& what, const std::string& va, const std::string& vb) {
            throw std::runtime_error("merge: partial " + std::to_string(i) + " has a different " +
                                     what + " (" + vb + ") than partial 0 (" + va + ")");
        };
        if (la.mode != lb.mode || la.bands != lb.bands || la.lambda_min != lb.lambda_min ||
            la.lambda_max != lb.lambda_max || la.preset != lb.preset)
            bad("spectral layout", la.preset + "/" + std::to_string(la.bands),
                lb.preset + "/" + std::to_string(lb.bands));
        if (a.film.width() != b.film.width() || a.film.height() != b.film.height())
            bad("image size",
                std::to_string(a.film.width()) + "x" + std::to_string(a.film.height()),
                std::to_string(b.film.width()) + "x" + std::to_string(b.film.height()));
        const IntRect& ra = a.film.region();
        const IntRect& rb = b.film.region();
        if (ra != rb)
            bad("region", range_text(ra.x0, ra.x1) + "," + range_text(ra.y0, ra.y1),
                range_text(rb.x0, rb.x1) + "," + range_text(rb.y0, rb.y1));
        if (a.info.scene_hash != b.info.scene_hash)
            bad("scene hash", a.info.scene_hash, b.info.scene_hash);
        if (a.info.seed != b.info.seed)
            bad("seed", std::to_string(a.info.seed), std::to_string(b.info.seed));
        if (a.info.filter != b.info.filter) bad("filter", a.info.filter, b.info.filter);
        if (a.info.integrator != b.info.integrator)
            bad("integrator", a.info.integrator, b.info.integrator);
    }

    std::vector<std::pair<uint64_t, uint64_t>> ranges;
    for (const PartialFile& p : parts) ranges.emplace_back(p.info.sample_begin, p.info.sample_end);
    std::sort(ranges.begin(), ranges.end());
    std::string listed;
    for (const auto& [b, e] : ranges) listed += (listed.empty() ? "" : ",") + range_text(b, e);
    bool contiguous = true;
    for (size_t i = 1; i < ranges.size(); ++i) {
        if (ranges[i].first < ranges[i - 1].second)
            throw std::runtime_error("merge: sample ranges overlap: [" +
                                     range_text(ranges[i - 1].first, ranges[i - 1].second) +
                                     ") and [" + range_text(ranges[i].first, ranges[i].second) +
                                     ") (all: " + listed + ")");
        if (ranges[i].first != ranges[i - 1].second) contiguous = false;
    }

    PartialFile out{a.info, Film(la, a.film.width(), a.film.height(), a.film.region())};
    out.film.metadata() = a.film.metadata();
    out.info.extra.clear();
    out.info.spp = 0;
    for (const PartialFile& p : parts) {
        p.film.accum().merge_into(out.film.accum());
        out.info.spp += p.info.spp;
    }
    out.info.sample_begin = ranges.front().first;
    out.info.sample_end = 0;
    for (const auto& r : ranges) out.info.sample_end = std::max(out.info.sample_end, r.second);

    stamp_merge_metadata(out, listed, contiguous, parts.size());
    return out;
}

void stamp_merge_metadata(PartialFile& out, const std::string& ranges, bool contiguous,
                          size_t merged) {
    auto& m = out.film.metadata();
    m["sample_ranges"] = ranges;
    m["sample_ranges_contiguous"] = contiguous ? "true" : "false";
    m["spp"] = std::to_string(out.info.spp);
    m["seed"] = std::to_string(out.info.seed);
    m["scene_hash"] = out.info.scene_hash;
    m["filter"] = out.info.filter;
    m["integrator"] = out.info.integrator;
    m["merged_partials"] = std::to_string(merged);
}

Film merge_partials(const std::vector<PartialFile>& parts) {
    return merge_partial_files(parts).film;
}

}  // namespace tessera
