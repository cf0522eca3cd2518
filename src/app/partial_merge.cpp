// Exact merges of partial files by path: reader threads, one shared sum under a lock, and the
// checks (same picture, complete, every range or region exactly once) that name the files.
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

/// What one file said about itself (kept for every file; the sums are not).
struct Seen {
    bool read = false;
    PartialInfo info;
    FilmLayout layout;
    int width = 0, height = 0;
    IntRect region;
};

std::string rect_text(const IntRect& r) {
    return fmt::format("[{},{})x[{},{})", r.x0, r.x1, r.y0, r.y1);
}

/// The first way b is another picture than a ("" when none). compare_region: ranges merge,
/// regions do not.
std::string picture_difference(const Seen& a, const Seen& b, bool compare_region) {
    auto diff = [](const char* what, const std::string& va, const std::string& vb) {
        return fmt::format("its {} is {}, that of the first is {}", what, vb, va);
    };
    const FilmLayout& la = a.layout;
    const FilmLayout& lb = b.layout;
    if (la.mode != lb.mode || la.bands != lb.bands || la.lambda_min != lb.lambda_min ||
        la.lambda_max != lb.lambda_max || la.preset != lb.preset)
        return diff("spectral layout", fmt::format("{}/{}", la.preset, la.bands),
                    fmt::format("{}/{}", lb.preset, lb.bands));
    if (a.width != b.width || a.height != b.height)
        return diff("image size", fmt::format("{}x{}", a.width, a.height),
                    fmt::format("{}x{}", b.width, b.height));
    if (compare_region && !(a.region == b.region))
        return diff("region", rect_text(a.region), rect_text(b.region));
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

/// The statistics of the pixels of r, from `from` into `to` (both cover r).
void copy_stats(const PixelStatsBuffer& from, PixelStatsBuffer& to, const IntRect& r) {
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) to.at(x, y) = from.at(x, y);
}

/// Reads every path on `jobs` threads and hands each file to add() under one lock, in the order
/// the reads finish. Stops at the first problem and throws it (for a deterministic message, the
/// one of the lowest index among the files read).
void read_each(const std::vector<std::string>& paths, int jobs, std::vector<Seen>& seen,
               const std::function<void(size_t, PartialFile&)>& add) {
    if (paths.empty()) throw std::runtime_error("no partial files given");
    std::map<std::string, size_t> first_index;
    for (size_t i = 0; i < paths.size(); ++i) {
        const auto [it, fresh] = first_index.emplace(paths[i], i);
        if (!fresh) throw std::runtime_error(paths[i] + " is given twice");
        if (!std::filesystem::exists(paths[i]))
            throw std::runtime_error("missing partial " + paths[i] + ": no such file");
    }
    seen.assign(paths.size(), Seen{});
    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false};
    std::mutex mutex;
    std::map<size_t, std::string> errors;
    auto worker = [&] {
        std::optional<PartialFile> buffer;  // one film per reader thread, reused for every file
        for (;;) {
            const size_t i = next.fetch_add(1);
            if (i >= paths.size() || failed.load()) return;
            try {
                read_partial_into(paths[i], buffer);
                PartialFile& p = *buffer;
                Seen s;
                s.read = true;
                s.info = p.info;
                s.info.extra.clear();
                s.layout = p.film.layout();
                s.width = p.film.width();
                s.height = p.film.height();
                s.region = p.film.region();
                if (p.info.extra.rfind("tessera-checkpoint", 0) == 0)
                    throw std::runtime_error(paths[i] + " is a render checkpoint, not a partial; "
                                             "continue it with `tessera render --resume`");
                std::lock_guard<std::mutex> lock(mutex);
                seen[i] = s;
                add(i, p);
            } catch (const std::exception& e) {
                std::lock_guard<std::mutex> lock(mutex);
                errors.emplace(i, e.what());
                failed.store(true);
            }
        }
    };
    std::vector<std::thread> threads;
    const size_t n = size_t(std::clamp(jobs, 1, int(std::max<size_t>(1, paths.size()))));
    for (size_t t = 1; t < n; ++t) threads.emplace_back(worker);
    worker();
    for (auto& t : threads) t.join();
    if (!errors.empty()) throw std::runtime_error(errors.begin()->second);
}

/// The film of the result, created from the first file added (sized by `region`).
struct Sum {
    std::unique_ptr<PartialFile> out;
    size_t reference = 0;  ///< index of the file the sum was created from
};

}  // namespace

PartialFile merge_partial_paths(const std::vector<std::string>& paths,
                                const PartialMergeOptions& options) {
    std::vector<Seen> seen;
    Sum sum;
    read_each(paths, options.jobs, seen, [&](size_t i, PartialFile& p) {
        const Seen& s = seen[i];
        if (!s.info.adaptive.empty())
            throw std::runtime_error(
                paths[i] + " is a partial of an adaptive render (" + s.info.adaptive +
                "), which holds every sample of its pixels: adaptive renders split by region, "
                "not by sample range (assemble them with tessera merge --regions)");
        if (s.info.sample_end < s.info.sample_begin ||
            s.info.spp != s.info.sample_end - s.info.sample_begin)
            throw std::runtime_error(fmt::format(
                "{} holds {} samples per pixel, not the {} of its range {}:{} (an interrupted "
                "render? rerun that range)",
                paths[i], s.info.spp, s.info.sample_end - s.info.sample_begin,
                s.info.sample_begin, s.info.sample_end));
        if (!sum.out) {
            sum.out = std::make_unique<PartialFile>(PartialFile{
                s.info, Film(s.layout, s.width, s.height, s.region)});
            sum.out->film.metadata() = p.film.metadata();
            sum.reference = i;
        } else {
            const std::string d = picture_difference(seen[sum.reference], s, true);
            if (!d.empty())
                throw std::runtime_error(paths[i] + " is another picture than " +
                                         paths[sum.reference] + ": " + d);
        }
        p.film.accum().merge_into(sum.out->film.accum());
    });
    // Name a mismatch against the first file named (the sum's reference may be another one).
    for (size_t i = 1; i < paths.size(); ++i) {
        const std::string d = picture_difference(seen[0], seen[i], true);
        if (!d.empty())
            throw std::runtime_error(paths[i] + " is another picture than " + paths[0] + ": " + d);
    }

    std::vector<size_t> order(paths.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto range = [&](size_t i) {
        return std::make_pair(seen[i].info.sample_begin, seen[i].info.sample_end);
    };
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return range(a) < range(b); });
    auto text = [&](size_t i) {
        return fmt::format("{}:{}", seen[i].info.sample_begin, seen[i].info.sample_end);
    };
    for (size_t k = 1; k < order.size(); ++k) {
        const size_t a = order[k - 1], b = order[k];
        if (range(a) == range(b))
            throw std::runtime_error("duplicate partials: " + paths[a] + " and " + paths[b] +
                                     " both hold samples " + text(a));
        if (seen[b].info.sample_begin < seen[a].info.sample_end)
            throw std::runtime_error("overlapping partials: " + paths[a] + " holds samples " +
                                     text(a) + ", " + paths[b] + " holds " + text(b));
    }
    if (options.spp) {
        uint64_t at = 0;
        for (size_t i : order) {
            if (seen[i].info.sample_begin > at)
                throw std::runtime_error(fmt::format(
                    "missing samples {}:{}: no partial holds them (of 0:{})", at,
                    seen[i].info.sample_begin, *options.spp));
            at = seen[i].info.sample_end;
        }
        if (at < *options.spp)
            throw std::runtime_error(fmt::format(
                "missing samples {}:{}: no partial holds them (of 0:{})", at, *options.spp,
                *options.spp));
        const size_t last = order.back();
        if (seen[last].info.sample_end > *options.spp)
            throw std::runtime_error(fmt::format("{} holds samples {}, beyond the {} asked for",
                                                 paths[last], text(last), *options.spp));
    }

    PartialFile out = std::move(*sum.out);
    out.info = seen[order.front()].info;
    out.info.extra.clear();
    out.info.spp = 0;
    bool contiguous = true;
    std::string listed;
    for (size_t k = 0; k < order.size(); ++k) {
        const Seen& s = seen[order[k]];
        out.info.spp += s.info.spp;
        out.info.sample_end = std::max(out.info.sample_end, s.info.sample_end);
        if (k > 0 && s.info.sample_begin != seen[order[k - 1]].info.sample_end) contiguous = false;
        listed += fmt::format("{}{}:{}", k ? "," : "", s.info.sample_begin, s.info.sample_end);
    }
    stamp_merge_metadata(out, listed, contiguous, paths.size());
    return out;
}

PartialFile assemble_region_paths(const std::vector<std::string>& paths, int jobs) {
    std::vector<Seen> seen;
    Sum sum;
    read_each(paths, jobs, seen, [&](size_t i, PartialFile& p) {
        const Seen& s = seen[i];
        if (!sum.out) {
            sum.out = std::make_unique<PartialFile>(
                PartialFile{s.info, Film(s.layout, s.width, s.height, {0, 0, s.width, s.height})});
            sum.out->film.metadata() = p.film.metadata();
            sum.reference = i;
        } else {
            const Seen& r = seen[sum.reference];
            std::string d = picture_difference(r, s, false);
            if (d.empty() && (r.info.sample_begin != s.info.sample_begin ||
                              r.info.sample_end != s.info.sample_end || r.info.spp != s.info.spp))
                d = fmt::format("its samples are {}:{} ({} spp), those of the first {}:{} ({} "
                                "spp)",
                                s.info.sample_begin, s.info.sample_end, s.info.spp,
                                r.info.sample_begin, r.info.sample_end, r.info.spp);
            if (!d.empty())
                throw std::runtime_error(paths[i] + " is another picture than " +
                                         paths[sum.reference] + ": " + d);
        }
        if (!s.info.adaptive.empty()) {
            // The region's pixels' own counts and sums: the spp and error channels, exactly as
            // the one-machine render has them.
            if (p.film.pixel_stats().empty())
                throw std::runtime_error(paths[i] + " is an adaptive render's partial without "
                                         "its pixel statistics (a checkpoint?)");
            PixelStatsBuffer& to = sum.out->film.pixel_stats();
            if (to.empty()) to.reset(sum.out->film.region());
            copy_stats(p.film.pixel_stats(), to, s.region);
        }
        p.film.accum().merge_into(sum.out->film.accum());
    });
    for (size_t i = 1; i < paths.size(); ++i) {
        std::string d = picture_difference(seen[0], seen[i], false);
        if (!d.empty())
            throw std::runtime_error(paths[i] + " is another picture than " + paths[0] + ": " + d);
    }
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
    for (const Seen& s : seen) {
        box = IntRect{std::min(box.x0, s.region.x0), std::min(box.y0, s.region.y0),
                      std::max(box.x1, s.region.x1), std::max(box.y1, s.region.y1)};
        area += uint64_t(s.region.width()) * uint64_t(s.region.height());
    }
    if (area != uint64_t(box.width()) * uint64_t(box.height())) {
        for (int y = box.y0; y < box.y1; ++y) {
            std::vector<std::pair<int, int>> spans;
            for (const Seen& s : seen)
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
    if (!(box == sum.out->film.region())) {
        PartialFile cropped{sum.out->info, Film(seen[0].layout, w, h, box)};
        cropped.film.metadata() = sum.out->film.metadata();
        sum.out->film.accum().merge_into(cropped.film.accum());
        if (!sum.out->film.pixel_stats().empty()) {
            cropped.film.pixel_stats().reset(box);
            copy_stats(sum.out->film.pixel_stats(), cropped.film.pixel_stats(), box);
        }
        *sum.out = std::move(cropped);
    }
    PartialFile out = std::move(*sum.out);
    out.info.extra.clear();
    out.film.metadata()["assembled_regions"] = std::to_string(paths.size());
    out.film.metadata()["spp"] = std::to_string(out.info.spp);
    return out;
}

}  // namespace tessera
