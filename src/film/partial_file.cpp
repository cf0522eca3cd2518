// Binary partial files (format in partial_file.h): streaming little-endian writer and a reader
// that validates every size before allocating, and the exact merge of partials.
#include "film/partial_file.h"

#include <cerrno>

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <mutex>
#include <stdexcept>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/fixed_point.h"

#if TESSERA_XXH_DISPATCH
// libxxhash's XXH3 with runtime dispatch (CMakeLists.txt): the widest vector unit of the CPU.
#define XXH_STATIC_LINKING_ONLY
#include <xxh_x86dispatch.h>
#include <xxhash.h>
#define TESSERA_XXH3_UPDATE XXH3_64bits_update_dispatch
#else
#define XXH_INLINE_ALL
#include <xxhash.h>
#define TESSERA_XXH3_UPDATE XXH3_64bits_update
#endif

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
        if (xxh_on_) TESSERA_XXH3_UPDATE(&xxh_, p, n);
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

/// The file's bytes, memory-mapped read-only: a merge reads each sum once, straight from the
/// page cache, with no copy into a buffer first.
class MappedFile {
  public:
    explicit MappedFile(const std::string& path) : path_(path) {
        fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd_ < 0) fail(std::string("cannot open: ") + std::strerror(errno));
        struct stat st {};
        if (::fstat(fd_, &st) != 0) fail("cannot determine the file size");
        if (!S_ISREG(st.st_mode)) fail("not a regular file");
        size_ = uint64_t(st.st_size);
        if (size_ == 0) fail("truncated (reading the magic)");
        void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
        if (p == MAP_FAILED) fail(std::string("cannot map: ") + std::strerror(errno));
        data_ = static_cast<const unsigned char*>(p);
    }
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    ~MappedFile() {
        if (data_) ::munmap(const_cast<unsigned char*>(data_), size_);
        if (fd_ >= 0) ::close(fd_);
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw std::runtime_error("partial file '" + path_ + "': " + what);
    }
    const unsigned char* data() const { return data_; }
    uint64_t size() const { return size_; }
    int fd() const { return fd_; }
    const std::string& path() const { return path_; }

  private:
    std::string path_;
    int fd_ = -1;
    const unsigned char* data_ = nullptr;
    uint64_t size_ = 0;
};

/// Little-endian fields read from the mapped bytes, every byte through the checksum (unless
/// `hashing` is off: a header-only read skips the sums and checks no checksum).
class Reader {
  public:
    Reader(const MappedFile& file, bool hashing) : file_(file), hashing_(hashing) {}
    [[noreturn]] void fail(const std::string& what) const { file_.fail(what); }
    /// The next n bytes (hashed), or a "truncated" error naming `what`.
    const unsigned char* take(uint64_t n, const char* what) {
        if (n > remaining()) fail(std::string("truncated (reading ") + what + ")");
        const unsigned char* p = file_.data() + pos_;
        if (hashing_) hash_.update(p, size_t(n));
        pos_ += n;
        return p;
    }
    void raw(void* p, size_t n, const char* what) { std::memcpy(p, take(n, what), n); }
    /// The next n bytes read (pread) into dst and hashed there, not through the mapping: the
    /// sums go through a small buffer that stays in the cache for the checksum and the add (or
    /// straight into the film), and the 4 KiB pages of a big file are never mapped.
    void read_into(void* dst, uint64_t n, const char* what) {
        if (n > remaining()) fail(std::string("truncated (reading ") + what + ")");
        auto* b = static_cast<unsigned char*>(dst);
        for (uint64_t done = 0; done < n;) {
            const ssize_t k = ::pread(file_.fd(), b + done, size_t(n - done), off_t(pos_ + done));
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) fail(std::string("read error (reading ") + what + ")");
            done += uint64_t(k);
        }
        if (hashing_) hash_.update(b, size_t(n));
        pos_ += n;
    }
    /// Skips n bytes unhashed (a header-only read passing the sums).
    void skip(uint64_t n, const char* what) {
        if (hashing_) throw std::logic_error("Reader::skip while hashing");
        take(n, what);
    }
    uint64_t u64(const char* what) {
        const unsigned char* b = take(8, what);
        uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= uint64_t(b[i]) << (8 * i);
        return v;
    }
    uint32_t u32(const char* what) {
        const unsigned char* b = take(4, what);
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
    /// A string's length, checked against `max` and what the file holds.
    uint64_t str_length(const char* what, uint64_t max = kMaxString) {
        const uint64_t n = u64(what);
        if (n > max || n > remaining()) fail(std::string("bad length of ") + what);
        return n;
    }
    std::string str(const char* what, uint64_t max = kMaxString) {
        const uint64_t n = str_length(what, max);
        const unsigned char* p = take(n, what);
        return std::string(reinterpret_cast<const char*>(p), size_t(n));
    }
    void select_checksum(uint32_t version) { hash_.select(version); }
    uint64_t hash() const { return hash_.value(); }
    uint64_t remaining() const { return file_.size() - pos_; }
    uint64_t position() const { return pos_; }

  private:
    const MappedFile& file_;
    bool hashing_;
    uint64_t pos_ = 0;
    Checksum hash_;
};

/// Everything before the sums: magic, version, layout, size, region, info, metadata, extra and
/// the sum count, each checked (sizes before anything is allocated).
PartialHeader parse_header(Reader& rd) {
    PartialHeader h;
    char magic[8];
    rd.raw(magic, 8, "the magic");
    if (std::memcmp(magic, kMagic, 8) != 0) rd.fail("not a Tessera partial file (bad magic)");
    const uint32_t version = h.version = rd.u32("the version");
    if (version < 1 || version > kPartialVersion)
        rd.fail("unsupported version " + std::to_string(version) + " (this Tessera reads 1 to " +
                std::to_string(kPartialVersion) + "; a newer Tessera wrote it?)");
    rd.select_checksum(version);

    const uint32_t mode = rd.u32("the layout");
    const int32_t bands = rd.i32("the layout");
    const float lmin = rd.f32("the layout"), lmax = rd.f32("the layout");
    const std::string preset = rd.str("the preset");
    try {
        if (mode == 0) {
            h.layout = FilmLayout::custom(bands, lmin, lmax);
            h.layout.preset = preset;
        } else if (mode == 1) {
            h.layout = FilmLayout::aov();
        } else {
            rd.fail("bad layout mode " + std::to_string(mode));
        }
    } catch (const std::invalid_argument& e) {
        rd.fail(std::string("bad layout: ") + e.what());
    }

    const int32_t width = h.width = rd.i32("the size");
    const int32_t height = h.height = rd.i32("the size");
    if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide)
        rd.fail("bad image size " + std::to_string(width) + "x" + std::to_string(height));
    IntRect& region = h.region;
    region.x0 = rd.i32("the region");
    region.y0 = rd.i32("the region");
    region.x1 = rd.i32("the region");
    region.y1 = rd.i32("the region");
    if (region.empty() || region.intersect({0, 0, width, height}) != region)
        rd.fail("region is empty or outside the image");
    const int32_t channels = rd.i32("the channel count");
    if (channels != h.layout.channels())
        rd.fail("channel count " + std::to_string(channels) + " does not match the layout (" +
                std::to_string(h.layout.channels()) + ")");
    // The sums come (nearly) last, 8 bytes each: a size the file cannot hold is refused before
    // the film is allocated (2^20 × 2^20 × channels would ask for terabytes).
    const uint64_t n_sums = uint64_t(region.width()) * uint64_t(region.height()) * uint64_t(channels);
    if (n_sums > rd.remaining() / 8)
        rd.fail("truncated: region " + std::to_string(region.width()) + "x" +
                std::to_string(region.height()) + " x " + std::to_string(channels) +
                " channels needs " + std::to_string(n_sums * 8) + " bytes of sums, the file has " +
                std::to_string(rd.remaining()) + " left");
    h.overflows = rd.u64("the overflow count");

    PartialInfo& info = h.info;
    info.scene_hash = rd.str("the scene hash");
    info.seed = rd.u64("the seed");
    info.filter = rd.str("the filter");
    info.integrator = rd.str("the integrator");
    info.sample_begin = rd.u64("the sample range");
    info.sample_end = rd.u64("the sample range");
    info.spp = rd.u64("spp");
    const uint64_t n_meta = rd.u64("the metadata count");
    if (n_meta > rd.remaining() / 16) rd.fail("bad metadata count");
    for (uint64_t i = 0; i < n_meta; ++i) {
        std::string k = rd.str("a metadata key");
        h.metadata[k] = rd.str("a metadata value");
    }
    info.extra = rd.str("the extra blob");
    const uint64_t n = rd.u64("the sum count");
    if (n != n_sums)
        rd.fail("sum count " + std::to_string(n) + " does not match region × channels (" +
                std::to_string(n_sums) + ")");
    if (n > rd.remaining() / 8) rd.fail("truncated (reading the sums)");
    h.sums_offset = rd.position();
    return h;
}

/// After the sums: the adaptive section (version 3) and the checksum. The statistics are
/// decoded into *stats when given (else only their length is checked); the checksum is checked
/// when the reader hashes.
void parse_tail(Reader& rd, PartialHeader& h, PixelStatsBuffer* stats) {
    h.info.adaptive.clear();
    h.has_stats = false;
    if (h.version >= 3) {
        h.info.adaptive = rd.str("the adaptive rule");
        const uint64_t n = rd.str_length("the adaptive statistics", rd.remaining());
        const unsigned char* p = rd.take(n, "the adaptive statistics");
        h.has_stats = n > 0;
        // A rule without statistics: a checkpoint written before the first window merged.
        if (h.info.adaptive.empty() && h.has_stats)
            rd.fail("adaptive statistics without an adaptive rule");
        if (stats && h.has_stats) {
            try {
                *stats = PixelStatsBuffer::from_bytes(
                    std::string(reinterpret_cast<const char*>(p), size_t(n)));
            } catch (const std::invalid_argument& e) {
                rd.fail(e.what());
            }
            if (!(stats->rect().intersect(h.region) == h.region))
                rd.fail("the adaptive statistics do not cover the region");
        }
    }
    const uint64_t expect = rd.hash();
    const uint64_t stored = rd.u64("the checksum");
    if (rd.remaining() != 0) rd.fail("trailing bytes after the checksum");
    if (h.hashed && stored != expect) rd.fail("checksum mismatch (file corrupted)");
}

/// d[k] += the k-th little-endian int64 of s (unaligned), k < n, saturating and counting as
/// fixed_add does. A block with no overflow (the rule: sums stay far from 2^63) is one wrapping
/// add that the compiler vectorises; a block with one is undone (wrapping subtraction is exact)
/// and redone by fixed_add, so the result is fixed_add's in every case.
// One clone per vector width, picked on the running CPU (the add is most of a merge's CPU).
// Not under ThreadSanitizer: the clones' ifunc resolver runs while the dynamic loader relocates
// the executable, before TSan's runtime is up, and crashes there (every TSan binary did).
#if defined(__SANITIZE_THREAD__)
#define TESSERA_ADD_ROW_CLONES
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define TESSERA_ADD_ROW_CLONES
#endif
#endif
#ifndef TESSERA_ADD_ROW_CLONES
#define TESSERA_ADD_ROW_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
TESSERA_ADD_ROW_CLONES
void add_row(int64_t* d, const unsigned char* s, size_t n, uint64_t& saturated) {
    constexpr size_t kBlock = 512;
    constexpr uint64_t kSign = uint64_t(1) << 63;
    for (size_t k0 = 0; k0 < n; k0 += kBlock) {
        const size_t m = std::min(kBlock, n - k0);
        int64_t* __restrict dd = d + k0;
        const unsigned char* __restrict ss = s + 8 * k0;
        uint64_t bad = 0;
        for (size_t k = 0; k < m; ++k) {
            uint64_t b;
            std::memcpy(&b, ss + 8 * k, 8);
            const uint64_t a = uint64_t(dd[k]), r = a + b;
            // Sign bit set: a signed overflow (a and b of one sign, r of the other), or r is
            // INT64_MIN, below kFixedMin (r & ~(r - 1), the lowest set bit, is then 2^63). Only
            // adds, ands and xors, so SSE2 vectorises it.
            bad |= ((a ^ r) & (b ^ r)) | (r & ~(r - 1));
            dd[k] = int64_t(r);
        }
        if (bad & kSign) {
            for (size_t k = 0; k < m; ++k) {
                int64_t b;
                std::memcpy(&b, ss + 8 * k, 8);
                dd[k] = int64_t(uint64_t(dd[k]) - uint64_t(b));
                fixed_add(dd[k], b, saturated);
            }
        }
    }
}

/// n little-endian int64 from (possibly unaligned) bytes.
void load_sums(int64_t* out, const unsigned char* p, size_t n) {
    std::memcpy(out, p, n * 8);
    to_from_little_endian(out, n);
}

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

/// True when `film` has exactly the layout, size and region of a header.
bool same_shape(const Film& film, const PartialHeader& h) {
    const FilmLayout& f = film.layout();
    const FilmLayout& l = h.layout;
    return f.mode == l.mode && f.bands == l.bands && f.lambda_min == l.lambda_min &&
           f.lambda_max == l.lambda_max && f.preset == l.preset && film.width() == h.width &&
           film.height() == h.height && film.region() == h.region;
}

/// The fields a header-first merge relies on, unchanged between its two reads of a file.
bool same_header(const PartialHeader& a, const PartialHeader& b) {
    const PartialInfo &x = a.info, &y = b.info;
    return a.version == b.version && a.width == b.width && a.height == b.height &&
           a.region == b.region && a.layout.channels() == b.layout.channels() &&
           a.layout.preset == b.layout.preset && x.scene_hash == y.scene_hash &&
           x.seed == y.seed && x.filter == y.filter && x.integrator == y.integrator &&
           x.sample_begin == y.sample_begin && x.sample_end == y.sample_end && x.spp == y.spp &&
           a.overflows == b.overflows;  // the adaptive rule follows the sums: compared after
}

}  // namespace

PartialFile read_partial(const std::string& path) {
    std::optional<PartialFile> p;
    read_partial_into(path, p);
    return std::move(*p);
}

void read_partial_into(const std::string& path, std::optional<PartialFile>& into) {
    const MappedFile file(path);
    Reader rd(file, true);
    PartialHeader h = parse_header(rd);
    if (into && same_shape(into->film, h)) {
        into->film.accum().reset_overflows();  // the same film again: every sum is read over
    } else {
        into.emplace(PartialFile{h.info, Film(h.layout, h.width, h.height, h.region)});
    }
    PartialFile& pf = *into;
    std::vector<int64_t>& d = pf.film.accum().data();
    for (size_t done = 0; done < d.size(); done += kSumChunk) {
        const size_t n = std::min(kSumChunk, d.size() - done);
        rd.read_into(d.data() + done, n * 8, "the sums");
        to_from_little_endian(d.data() + done, n);
    }
    pf.film.pixel_stats() = PixelStatsBuffer();
    parse_tail(rd, h, &pf.film.pixel_stats());
    pf.info = h.info;
    pf.film.metadata() = std::move(h.metadata);
    pf.film.accum().add_overflows(h.overflows);
}

PartialHeader read_partial_header(const std::string& path) {
    const MappedFile file(path);
    Reader rd(file, false);
    PartialHeader h = parse_header(rd);
    h.hashed = false;
    rd.skip(uint64_t(h.region.width()) * uint64_t(h.region.height()) *
                uint64_t(h.layout.channels()) * 8,
            "the sums");
    parse_tail(rd, h, nullptr);
    return h;
}

PartialHeader header_of(const PartialFile& p) {
    PartialHeader h;
    h.info = p.info;
    h.layout = p.film.layout();
    h.width = p.film.width();
    h.height = p.film.height();
    h.region = p.film.region();
    h.overflows = p.film.accum().overflows();
    h.metadata = p.film.metadata();
    h.has_stats = !p.film.pixel_stats().empty();
    return h;
}

uint64_t add_partial_sums(const std::vector<std::string>& paths,
                          const std::vector<PartialHeader>& expect, AccumBuffer& into,
                          RowLocks* locks, std::vector<PixelStatsBuffer>* stats) {
    struct Open {
        std::unique_ptr<MappedFile> file;
        std::unique_ptr<Reader> rd;
        PartialHeader h;
    };
    std::vector<Open> files(paths.size());
    int y_lo = into.rect().y1, y_hi = into.rect().y0;
    for (size_t i = 0; i < paths.size(); ++i) {
        Open& f = files[i];
        f.file = std::make_unique<MappedFile>(paths[i]);
        f.rd = std::make_unique<Reader>(*f.file, true);
        f.h = parse_header(*f.rd);
        if (!same_header(f.h, expect[i]))
            f.rd->fail("changed while it was merged (its header is not the one read first)");
        const IntRect& r = f.h.region;
        if (!(into.rect().intersect(r) == r) || into.channels() != f.h.layout.channels())
            throw std::logic_error("add_partial_sums: the region is not inside the sum");
        y_lo = std::min(y_lo, r.y0);
        y_hi = std::max(y_hi, r.y1);
    }
    uint64_t saturated = 0;
    std::vector<unsigned char> buf;
    std::vector<int64_t> swapped;
    // Row-major over the sum: each row of it is read and written once for all the files, while
    // it is in the cache, and each file's row passes through its checksum on the way (the rows
    // of every file are read in order).
    for (int y = y_lo; y < y_hi; ++y) {
        std::unique_lock<std::mutex> lock;
        if (locks) lock = std::unique_lock<std::mutex>(locks->of_row(y));
        for (Open& f : files) {
            const IntRect& r = f.h.region;
            if (y < r.y0 || y >= r.y1) continue;
            const size_t n = size_t(r.width()) * size_t(f.h.layout.channels());
            buf.resize(n * 8);
            f.rd->read_into(buf.data(), n * 8, "the sums");
            int64_t* d = into.pixel(r.x0, y);
            if constexpr (std::endian::native == std::endian::big) {
                swapped.resize(n);
                load_sums(swapped.data(), buf.data(), n);
                for (size_t k = 0; k < n; ++k) fixed_add(d[k], swapped[k], saturated);
            } else {
                add_row(d, buf.data(), n, saturated);
            }
        }
    }
    for (size_t i = 0; i < files.size(); ++i) {
        Open& f = files[i];
        parse_tail(*f.rd, f.h, stats ? &(*stats)[i] : nullptr);
        if (f.h.info.adaptive != expect[i].info.adaptive || f.h.has_stats != expect[i].has_stats)
            f.rd->fail("changed while it was merged (its header is not the one read first)");
        saturated += f.h.overflows;
    }
    return saturated;
}

namespace {

std::string region_text(const IntRect& r) {
    return range_text(r.x0, r.x1) + "," + range_text(r.y0, r.y1);
}

}  // namespace

std::string partial_picture_difference(const PartialHeader& a, const PartialHeader& b,
                                       bool compare_region) {
    auto diff = [](const char* what, const std::string& va, const std::string& vb) {
        return std::string("its ") + what + " is " + vb + ", that of the first is " + va;
    };
    const FilmLayout& la = a.layout;
    const FilmLayout& lb = b.layout;
    if (la.mode != lb.mode || la.bands != lb.bands || la.lambda_min != lb.lambda_min ||
        la.lambda_max != lb.lambda_max || la.preset != lb.preset)
        return diff("spectral layout", la.preset + "/" + std::to_string(la.bands),
                    lb.preset + "/" + std::to_string(lb.bands));
    if (a.width != b.width || a.height != b.height)
        return diff("image size", std::to_string(a.width) + "x" + std::to_string(a.height),
                    std::to_string(b.width) + "x" + std::to_string(b.height));
    if (compare_region && !(a.region == b.region))
        return diff("region", region_text(a.region), region_text(b.region));
    if (a.info.scene_hash != b.info.scene_hash)
        return diff("scene hash", a.info.scene_hash, b.info.scene_hash) +
               " (another scene, or the scene file changed)";
    if (a.info.seed != b.info.seed)
        return diff("seed", std::to_string(a.info.seed), std::to_string(b.info.seed));
    if (a.info.filter != b.info.filter) return diff("filter", a.info.filter, b.info.filter);
    if (a.info.integrator != b.info.integrator)
        return diff("integrator", a.info.integrator, b.info.integrator);
    if (a.info.adaptive != b.info.adaptive) {
        auto rule = [](const std::string& r) {
            return r.empty() ? std::string("none (uniform sampling)") : "adaptive " + r;
        };
        return diff("sampling", rule(a.info.adaptive), rule(b.info.adaptive));
    }
    return "";
}

void check_mergeable(const PartialHeader& h, const std::string& name) {
    // A checkpoint's windows may hold different sample counts, so it is no sample range.
    if (h.info.extra.rfind("tessera-checkpoint", 0) == 0)
        throw std::runtime_error(name + " is a render checkpoint, not a partial; continue it "
                                        "with `tessera render --resume`");
}

RangeMerge check_range_merge(const std::vector<PartialHeader>& parts,
                             const std::vector<std::string>& names, std::optional<uint64_t> spp) {
    if (parts.empty()) throw std::runtime_error("no partial files given");
    for (size_t i = 0; i < parts.size(); ++i) {
        const PartialInfo& s = parts[i].info;
        check_mergeable(parts[i], names[i]);
        if (!s.adaptive.empty())
            throw std::runtime_error(
                names[i] + " is a partial of an adaptive render (" + s.adaptive +
                "), which holds every sample of its pixels: adaptive renders split by region, "
                "not by sample range (assemble them with tessera merge --regions)");
        if (s.sample_end < s.sample_begin || s.spp != s.sample_end - s.sample_begin)
            throw std::runtime_error(
                names[i] + " holds " + std::to_string(s.spp) + " samples per pixel, not the " +
                std::to_string(s.sample_end - s.sample_begin) + " of its range " +
                range_text(s.sample_begin, s.sample_end) +
                " (an interrupted render? rerun that range)");
        if (i > 0) {
            const std::string d = partial_picture_difference(parts[0], parts[i], true);
            if (!d.empty())
                throw std::runtime_error(names[i] + " is another picture than " + names[0] +
                                         ": " + d);
        }
    }
    std::vector<size_t> order(parts.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto range = [&](size_t i) {
        return std::make_pair(parts[i].info.sample_begin, parts[i].info.sample_end);
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return range(a) < range(b); });
    auto text = [&](size_t i) { return range_text(range(i).first, range(i).second); };
    for (size_t k = 1; k < order.size(); ++k) {
        const size_t a = order[k - 1], b = order[k];
        if (range(a) == range(b))
            throw std::runtime_error("duplicate partials: " + names[a] + " and " + names[b] +
                                     " both hold samples " + text(a));
        if (range(b).first < range(a).second)
            throw std::runtime_error("overlapping partials: " + names[a] + " holds samples " +
                                     text(a) + ", " + names[b] + " holds " + text(b));
    }
    if (spp) {
        uint64_t at = 0;
        auto missing = [&](uint64_t to) {
            return std::runtime_error("missing samples " + range_text(at, to) +
                                      ": no partial holds them (of 0:" + std::to_string(*spp) +
                                      ")");
        };
        for (size_t i : order) {
            if (range(i).first > at) throw missing(range(i).first);
            at = range(i).second;
        }
        if (at < *spp) throw missing(*spp);
        const size_t last = order.back();
        if (range(last).second > *spp)
            throw std::runtime_error(names[last] + " holds samples " + text(last) +
                                     ", beyond the " + std::to_string(*spp) + " asked for");
    }
    RangeMerge m;
    m.info = parts[order.front()].info;
    m.info.extra.clear();
    m.info.spp = 0;
    m.info.sample_end = 0;
    for (size_t k = 0; k < order.size(); ++k) {
        const PartialInfo& s = parts[order[k]].info;
        m.info.spp += s.spp;
        m.info.sample_end = std::max(m.info.sample_end, s.sample_end);
        if (k > 0 && s.sample_begin != parts[order[k - 1]].info.sample_end) m.contiguous = false;
        m.ranges += (k ? "," : "") + range_text(s.sample_begin, s.sample_end);
    }
    return m;
}

PartialFile merge_partial_files(const std::vector<PartialFile>& parts) {
    if (parts.empty()) throw std::runtime_error("merge: no partial files given");
    std::vector<PartialHeader> headers;
    std::vector<std::string> names;
    for (size_t i = 0; i < parts.size(); ++i) {
        headers.push_back(header_of(parts[i]));
        names.push_back("partial " + std::to_string(i));
    }
    RangeMerge m;
    try {
        m = check_range_merge(headers, names, std::nullopt);
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(std::string("merge: ") + e.what());
    }
    const PartialFile& a = parts.front();
    PartialFile out{m.info, Film(a.film.layout(), a.film.width(), a.film.height(), a.film.region())};
    out.film.metadata() = a.film.metadata();
    for (const PartialFile& p : parts) p.film.accum().merge_into(out.film.accum());
    stamp_merge_metadata(out, m.ranges, m.contiguous, parts.size());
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
