// Exact merges of partial files by path: the checks (same picture, complete, every range or
// region exactly once) from the headers first, naming the files, then groups of files added by
// reader threads into one sum, row by row under row locks.
#include "app/partial_merge.h"

#include <algorithm>
#include <atomic>
#include <functional>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

namespace tessera {

namespace {

std::string rect_text(const IntRect& r) {
    return fmt::format("[{},{})x[{},{})", r.x0, r.x1, r.y0, r.y1);
}

/// Every path's header, checked for what no merge takes (a path given twice, a missing or
/// unreadable file, a checkpoint); the sums are not read. A problem throws, naming the file.
std::vector<PartialHeader> read_headers(const std::vector<std::string>& paths) {
    if (paths.empty()) throw std::runtime_error("no partial files given");
    std::map<std::string, size_t> first_index;
    for (size_t i = 0; i < paths.size(); ++i) {
        const auto [it, fresh] = first_index.emplace(paths[i], i);
        if (!fresh) throw std::runtime_error(paths[i] + " is given twice");
        if (!std::filesystem::exists(paths[i]))
            throw std::runtime_error("missing partial " + paths[i] + ": no such file");
    }
    std::vector<PartialHeader> headers;
    for (size_t i = 0; i < paths.size(); ++i) {
        headers.push_back(read_partial_header(paths[i]));
        check_mergeable(headers.back(), paths[i]);
    }
    return headers;
}

/// Adds every file's sums into `sum`: the files in `jobs` groups (consecutive indices), each
/// group by one thread in one row-major pass over the sum (rows under RowLocks, so the groups
/// pipeline), the statistics of adaptive regions into `stats` when given. A problem throws (for
/// a deterministic message, the one of the group of the lowest index that failed).
void add_all(const std::vector<std::string>& paths, const std::vector<PartialHeader>& headers,
             int jobs, AccumBuffer& sum, PixelStatsBuffer* stats) {
    RowLocks locks(sum.rect());
    std::mutex mutex;
    std::map<size_t, std::string> errors;
    uint64_t overflows = 0;
    const size_t n = size_t(std::clamp(jobs, 1, int(std::max<size_t>(1, paths.size()))));
    auto group = [&](size_t g) {
        const size_t first = paths.size() * g / n, last = paths.size() * (g + 1) / n;
        const std::vector<std::string> p(paths.begin() + long(first), paths.begin() + long(last));
        const std::vector<PartialHeader> h(headers.begin() + long(first),
                                           headers.begin() + long(last));
        std::vector<PixelStatsBuffer> own(stats ? p.size() : 0);
        try {
            const uint64_t o = add_partial_sums(p, h, sum, &locks, stats ? &own : nullptr);
            std::lock_guard<std::mutex> lock(mutex);
            overflows += o;
            for (size_t i = 0; i < own.size(); ++i) {
                if (own[i].empty()) continue;
                const IntRect& r = h[i].region;
                for (int y = r.y0; y < r.y1; ++y)
                    for (int x = r.x0; x < r.x1; ++x) stats->at(x, y) = own[i].at(x, y);
            }
        } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(mutex);
            errors.emplace(first, e.what());
        }
    };
    std::vector<std::thread> threads;
    for (size_t g = 1; g < n; ++g) threads.emplace_back(group, g);
    group(0);
    for (auto& t : threads) t.join();
    if (!errors.empty()) throw std::runtime_error(errors.begin()->second);
    sum.add_overflows(overflows);
}

}  // namespace

PartialFile merge_partial_paths(const std::vector<std::string>& paths,
                                const PartialMergeOptions& options) {
    // Every check from the headers first: a bad set of partials is refused before any sum is
    // read (and nothing is written).
    const std::vector<PartialHeader> headers = read_headers(paths);
    const RangeMerge m = check_range_merge(headers, paths, options.spp);
    const PartialHeader& a = headers.front();
    PartialFile out{m.info, Film(a.layout, a.width, a.height, a.region)};
    out.film.metadata() = a.metadata;
    add_all(paths, headers, options.jobs, out.film.accum(), nullptr);
    stamp_merge_metadata(out, m.ranges, m.contiguous, paths.size());
    return out;
}

PartialFile assemble_region_paths(const std::vector<std::string>& paths, int jobs) {
    const std::vector<PartialHeader> seen = read_headers(paths);
    for (size_t i = 1; i < paths.size(); ++i) {
        const PartialHeader &r = seen[0], &s = seen[i];
        std::string d = partial_picture_difference(r, s, false);
        if (d.empty() && (r.info.sample_begin != s.info.sample_begin ||
                          r.info.sample_end != s.info.sample_end || r.info.spp != s.info.spp))
            d = fmt::format("its samples are {}:{} ({} spp), those of the first {}:{} ({} spp)",
                            s.info.sample_begin, s.info.sample_end, s.info.spp,
                            r.info.sample_begin, r.info.sample_end, r.info.spp);
        if (!d.empty())
            throw std::runtime_error(paths[i] + " is another picture than " + paths[0] + ": " + d);
    }
    for (size_t i = 0; i < paths.size(); ++i)
        if (!seen[i].info.adaptive.empty() && !seen[i].has_stats)
            throw std::runtime_error(paths[i] + " is an adaptive render's partial without its "
                                     "pixel statistics (a checkpoint?)");
    for (size_t a = 0; a < paths.size(); ++a)
        for (size_t b = a + 1; b < paths.size(); ++b)
            if (!seen[a].region.intersect(seen[b].region).empty())
                throw std::runtime_error("overlapping regions: " + paths[a] + " holds " +
                                         rect_text(seen[a].region) + ", " + paths[b] + " holds " +
                                         rect_text(seen[b].region));
    // The image assembled is the bounding box of the regions (the whole image, or the scene's
    // crop window); disjoint regions cover it exactly when their areas add up to it.
    const int w = seen[0].width, h = seen[0].height;
    IntRect box = seen[0].region;
    uint64_t area = 0;
    for (const PartialHeader& s : seen) {
        box = IntRect{std::min(box.x0, s.region.x0), std::min(box.y0, s.region.y0),
                      std::max(box.x1, s.region.x1), std::max(box.y1, s.region.y1)};
        area += uint64_t(s.region.width()) * uint64_t(s.region.height());
    }
    if (area != uint64_t(box.width()) * uint64_t(box.height())) {
        for (int y = box.y0; y < box.y1; ++y) {
            std::vector<std::pair<int, int>> spans;
            for (const PartialHeader& s : seen)
                if (y >= s.region.y0 && y < s.region.y1) spans.emplace_back(s.region.x0, s.region.x1);
            std::sort(spans.begin(), spans.end());
            int x = box.x0;
            for (const auto& [x0, x1] : spans) {
                if (x0 > x) break;
                x = std::max(x, x1);
            }
            if (x < box.x1)
                throw std::runtime_error(fmt::format(
                    "missing region: pixel ({}, {}) of {} ({}x{} image) is in none of the {} "
                    "partials",
                    x, y, rect_text(box), w, h, paths.size()));
        }
    }
    PartialFile out{seen[0].info, Film(seen[0].layout, w, h, box)};
    out.film.metadata() = seen[0].metadata;
    // An adaptive render's regions: each pixel's own counts and sums, for the spp and error
    // channels exactly as the one-machine render has them.
    PixelStatsBuffer* stats = nullptr;
    if (!seen[0].info.adaptive.empty()) {
        out.film.pixel_stats().reset(box);
        stats = &out.film.pixel_stats();
    }
    add_all(paths, seen, jobs, out.film.accum(), stats);
    out.info.extra.clear();
    out.film.metadata()["assembled_regions"] = std::to_string(paths.size());
    out.film.metadata()["spp"] = std::to_string(out.info.spp);
    return out;
}

}  // namespace tessera
