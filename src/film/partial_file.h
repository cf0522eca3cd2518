// Partial renders and checkpoints: the film's exact fixed-point sums in a binary file, and the
// exact merge of partials that rendered disjoint sample ranges of the same picture.
//
// File format (all integers little-endian; str = u64 byte count + bytes):
//   "TSRPART1"  u32 version (1)
//   layout:     u32 mode (0 spectral, 1 aov)  i32 bands  f32 lambda_min  f32 lambda_max  str preset
//   image:      i32 width  i32 height  i32 region x0 y0 x1 y1  i32 channels  u64 overflows
//   info:       str scene_hash  u64 seed  str filter  str integrator  u64 sample_begin
//               u64 sample_end  u64 spp
//   metadata:   u64 n, then n × (str key, str value)     (Film::metadata())
//   extra:      str                                      (opaque, e.g. the sampler's counts)
//   sums:       u64 n = region w·h·channels, then n × i64 (AccumBuffer::data(), row-major)
//   adaptive:   (version 3) str rule ("" for a uniform render; else PartialInfo::adaptive)
//               str stats (Film::pixel_stats() as PixelStatsBuffer::to_bytes(); "" for none)
//   checksum:   u64 XXH3-64 of every byte before it (version 1, still read: FNV-1a)
// Versions 1 and 2 (no adaptive section) are still read, as uniform renders.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "film/film.h"

namespace tessera {

struct PartialInfo {
    std::string scene_hash;
    uint64_t seed = 0;
    std::string filter;      ///< filter name and radius, e.g. "gaussian:1.5" (compared verbatim)
    std::string integrator;  ///< compared verbatim
    uint64_t sample_begin = 0, sample_end = 0;  ///< sample indices [begin, end) rendered
    uint64_t spp = 0;                           ///< samples per pixel contained
    std::string extra;                          ///< opaque blob, carried unchanged
    /// Adaptive renders: the rule, "threshold=E,min_spp=M,step=S" (compared verbatim; spp is
    /// then the maximum) and the film carries every sampled pixel's statistics; "" otherwise.
    std::string adaptive;
};

struct PartialFile {
    PartialInfo info;
    Film film;  ///< sums, overflow count and metadata as written
};

inline constexpr uint32_t kPartialVersion = 3;

/// Writes film's exact state and info to path (via path + ".tmp" and a rename). Throws
/// std::runtime_error naming the path.
void write_partial(const std::string& path, const Film& film, const PartialInfo& info);

/// Reads a partial file, validating magic, version, layout, sizes, length and checksum. Throws
/// std::runtime_error naming the path and what is wrong.
PartialFile read_partial(const std::string& path);

/// What a partial file says about itself, without its sums: `tessera merge` checks every
/// file's header (same picture, every range or region once) before it reads any sums.
struct PartialHeader {
    uint32_t version = 0;
    PartialInfo info;  ///< extra and adaptive included
    FilmLayout layout;
    int width = 0, height = 0;
    IntRect region;
    uint64_t overflows = 0;
    std::map<std::string, std::string> metadata;
    bool has_stats = false;     ///< an adaptive section with pixel statistics
    uint64_t sums_offset = 0;   ///< byte offset of the first sum
    bool hashed = true;         ///< false: read without checking the checksum (header only)
};

/// The header of a partial file, its length and its trailing sections checked, its sums
/// skipped (and its checksum not checked: add_partial_sums does that). Throws
/// std::runtime_error naming the path and what is wrong.
PartialHeader read_partial_header(const std::string& path);

/// The header of a partial already in memory (for the checks merge_partial_files shares).
PartialHeader header_of(const PartialFile& p);

/// One mutex per band of rows of a sum, so reader threads add different files into it at once.
class RowLocks {
  public:
    explicit RowLocks(const IntRect& rect, int band = 16)
        : y0_(rect.y0), band_(band), locks_(new std::mutex[size_t(rect.height() / band + 1)]) {}
    std::mutex& of_row(int y) { return locks_[size_t((y - y0_) / band_)]; }

  private:
    int y0_, band_;
    std::unique_ptr<std::mutex[]> locks_;
};

/// Adds the sums of the partials at `paths` into `into` (over each one's region, which must lie
/// inside into's rect) row by row of the sum: each row of `into` is read and written once for
/// all the files while it is in the cache, and each file's row is read (pread into a small
/// buffer), passed through its checksum and added (saturating) there, under locks->of_row when
/// given (threads adding other groups of files at once). Each file's header must still be
/// expect[i] (read by read_partial_header). Decodes the pixel statistics into (*stats)[i] when
/// given (sized like paths). Returns the overflows to add to the sum (the files' own and the
/// saturations here). Throws std::runtime_error naming the path (corrupt, truncated, changed);
/// into then holds part of the sums.
uint64_t add_partial_sums(const std::vector<std::string>& paths,
                          const std::vector<PartialHeader>& expect, AccumBuffer& into,
                          RowLocks* locks, std::vector<PixelStatsBuffer>* stats);

/// The first way b is another picture than a ("" when none): spectral layout, image size,
/// region (if compare_region: ranges merge, regions do not), scene hash, seed, filter,
/// integrator, adaptive rule; as "its X is B, that of the first is A".
std::string partial_picture_difference(const PartialHeader& a, const PartialHeader& b,
                                       bool compare_region);

/// Throws, naming `name`, for a partial no merge takes (a render checkpoint).
void check_mergeable(const PartialHeader& h, const std::string& name);

/// The checks of a merge of sample ranges, from the headers alone, each refusal naming the
/// file(s) by names[i]: a checkpoint, an adaptive render's partial, fewer samples than its
/// range (interrupted), another picture than the first, two of one range (duplicate) or of
/// overlapping ranges; with spp, samples of [0, spp) in no partial (missing) or beyond it.
/// Returns the merged info (the first range's, spp summed, end the largest, extra empty) and
/// the ranges sorted ("A:B,C:D") and whether they are contiguous.
struct RangeMerge {
    PartialInfo info;
    std::string ranges;
    bool contiguous = true;
};
RangeMerge check_range_merge(const std::vector<PartialHeader>& parts,
                             const std::vector<std::string>& names, std::optional<uint64_t> spp);

/// The metadata a merge of `merged` partials records (their ranges as "a:b,c:d", whether they are
/// contiguous, and the merged spp/seed/scene hash/filter/integrator from out.info); the one
/// place both merge paths (merge_partial_files and tessera merge's streaming merge) write it.
void stamp_merge_metadata(PartialFile& out, const std::string& ranges, bool contiguous,
                          size_t merged);

/// read_partial into `into`, reusing its film's memory when the file has the same layout, size
/// and region (a merge reads many same-shaped files: a fresh film per file costs more in page
/// faults and unmapping than reading it). On an error `into` holds an unspecified film.
void read_partial_into(const std::string& path, std::optional<PartialFile>& into);

/// Exact merge: sums added as int64 (saturating, overflows counted), overflow counts added.
/// Refuses render checkpoints (extra starting with "tessera-checkpoint"). Requires at least
/// one partial, identical layout, size, region, scene hash, seed, filter and
/// integrator, and pairwise disjoint sample ranges; throws std::runtime_error describing the
/// mismatch otherwise. The result's info: fields of the first partial, spp summed, extra empty;
/// sample range = the union if the ranges are contiguous, else [min begin, max end).
/// Film metadata: that of the first partial, plus "sample_ranges" ("A:B,C:D" sorted),
/// "sample_ranges_contiguous" ("true"/"false"), "spp", "seed", "scene_hash", "filter",
/// "integrator" and "merged_partials" (count).
PartialFile merge_partial_files(const std::vector<PartialFile>& parts);

/// merge_partial_files(parts).film.
Film merge_partials(const std::vector<PartialFile>& parts);

}  // namespace tessera
