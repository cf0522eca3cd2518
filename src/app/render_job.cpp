// make_render_job: the scene file parsed and built, then the flags applied over its settings
// (resolution, spp, seed, integrator, spectrum, filter, region, sample range) — one RenderJob.
#include "app/render_job.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "app/content_hash.h"
#include "app/render_flags.h"
#include "app/resource_check.h"
#include "scene/parser.h"
#include "scene/scene_builder.h"

namespace tessera {

namespace {

std::string scene_hash(const SceneDesc& desc) {
    uint64_t h = 1469598103934665603ULL;
    for (const auto& f : desc.files) {
        std::ifstream in(f, std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        h = fnv1a(ss.str(), h);
    }
    return fmt::format("{:016x}", h);
}

/// The Film parameter that set the larger image edge (the Film directive when neither is given).
[[noreturn]] void fail_at_resolution(const SceneDesc& desc, const RenderSettings& st,
                                     const std::string& message) {
    const ParamDict& fp = desc.film.params;
    const Param* x = fp.find("xresolution");
    const Param* y = fp.find("yresolution");
    const Param* p = (y && (!x || st.height > st.width)) ? y : x;
    if (p) fp.fail(*p, message);
    throw SceneError(desc.film.loc, "Film \"" + desc.film.type + "\": " + message);
}

/// Counts the flags or the file set that no render can use (thread, tile and sample counts past
/// what the sampler's integers and fixed-point sums hold), then the memory the film, tiles and
/// per-thread images need against the memory available; each refusal names its flag or its
/// Film/Sampler parameter with file:line:col.
void check_resources(const RenderJob& job, const RenderCommandOptions& o) {
    const RenderSettings& st = job.built.settings;
    const SceneDesc& desc = job.desc;
    if (job.threads > kMaxThreads)
        throw FlagError(fmt::format("--threads: {} is more than the {} render threads Tessera "
                                    "starts (this machine has {} hardware threads)",
                                    job.threads, kMaxThreads, std::thread::hardware_concurrency()));
    if (o.tile_size > kMaxTileSize)
        throw FlagError(fmt::format("--tile-size: {} is more than {} pixels (a window larger than "
                                    "the image is clipped to it anyway)",
                                    o.tile_size, kMaxTileSize));
    const bool stochastic = o.sampler == "stochastic";
    if (!stochastic && tile_count_checked(job.threads, o.tile_multiplier) < 0)
        throw FlagError(fmt::format("--tile-multiplier: {} x {} threads asks for more than {} "
                                    "tile buffers",
                                    o.tile_multiplier, job.threads, kMaxTiles));
    // Sample counts: a pixel's weight sum saturates past 2^31 samples (core/fixed_point.h).
    const uint64_t spp_asked = job.sample_end - job.sample_begin;
    if (job.sample_end > kMaxSpp) {
        const std::string msg = fmt::format(
            "{} samples per pixel is more than {} (2^31): the fixed-point weight sum of a pixel "
            "would saturate and the image be wrong",
            job.partial ? job.sample_end : spp_asked, kMaxSpp);
        if (job.partial) throw FlagError("--sample-range: " + o.sample_range + ": " + msg);
        if (o.spp) throw FlagError("--spp: " + msg);
        const Param* p = desc.sampler.params.find("pixelsamples");
        if (p) desc.sampler.params.fail(*p, msg);
        throw SceneError(desc.sampler.loc, msg);
    }

    RenderShape shape;
    shape.region_width = job.region.width();
    shape.region_height = job.region.height();
    shape.channels = job.layout.channels();
    shape.value_channels = job.layout.value_channels();
    shape.border = job.splatter->border();
    shape.stochastic = stochastic;
    shape.threads = job.threads;
    shape.tile_size = o.tile_size;
    shape.tile_multiplier = o.tile_multiplier;
    shape.png = !o.png.empty() || lower_extension(st.filename) == ".png";
    const RenderMemory need = render_memory(shape);
    const MemoryLimit have = available_memory();
    // A saturated need (more than 2^64 B) is refused even where no limit was found.
    if (need.total() <= have.bytes && need.total() != UINT64_MAX) {
        if (job.width > kMaxImageEdge || job.height > kMaxImageEdge)
            fail_at_resolution(desc, st, fmt::format("{}x{} is larger than {} pixels on a side",
                                                     job.width, job.height, kMaxImageEdge));
        return;
    }
    const std::string msg = fmt::format(
        "the {}x{} image ({} channels, {} sampler, {} threads) needs {} ({}), more than the {} "
        "available ({}); refused before rendering",
        shape.region_width, shape.region_height, shape.channels, stochastic ? "stochastic" : "tiled",
        job.threads, format_bytes(need.total()), need.breakdown(), format_bytes(have.bytes),
        have.source);
    if (need.tiles > need.master) {
        if (stochastic)
            throw FlagError("--threads/--sampler stochastic: one full image per thread: " + msg);
        throw FlagError("--threads/--tile-size/--tile-multiplier: " + msg);
    }
    if (!o.resolution.empty()) throw FlagError("--resolution: " + msg);
    if (!o.crop.empty()) throw FlagError("--crop: " + msg);
    fail_at_resolution(desc, st, msg);
}

}  // namespace

std::unique_ptr<RenderJob> make_render_job(const RenderCommandOptions& o) {
    auto job = std::make_unique<RenderJob>();
    ParseOptions po;
    job->desc = parse_scene_file(o.scene, po);
    SceneDesc& desc = job->desc;
    BuildOptions bo;
    bo.lenient = o.lenient;
    bo.integrator_override = o.integrator;
    job->built = build_scene(desc, bo);
    BuiltScene& built = job->built;
    RenderSettings& st = built.settings;

    // ---- flags override the scene file ----
    int& width = job->width;
    int& height = job->height;
    width = st.width;
    height = st.height;
    if (!o.resolution.empty()) {
        const auto v = parse_ints("--resolution", o.resolution, 'x', 2);
        if (v[0] <= 0 || v[1] <= 0 || v[0] > 65536 || v[1] > 65536)
            throw FlagError("--resolution: width and height must be in [1, 65536], got \"" +
                            o.resolution + "\"");
        width = int(v[0]);
        height = int(v[1]);
    }
    const uint64_t spp = job->spp = o.spp.value_or(st.spp);
    job->seed = o.seed.value_or(st.seed);
    job->threads = o.threads.value_or(int(std::max(1u, std::thread::hardware_concurrency())));
    IntegratorOptions& io = job->integrator_options;
    io = st.integrator;
    if (!o.integrator.empty()) io.name = o.integrator;
    if (o.max_depth) io.max_depth = *o.max_depth;
    std::unique_ptr<Integrator>& integrator = job->integrator;
    try {
        integrator = make_integrator(io);
    } catch (const std::invalid_argument& e) {
        throw FlagError(std::string("--integrator: ") + e.what());
    }
    FilmLayout& layout = job->layout;
    layout = FilmLayout::from_preset("s18v");
    if (st.spectral_film) layout = st.layout;
    if (!o.spectrum.empty()) {
        try {
            layout = FilmLayout::from_preset(o.spectrum);
        } catch (const std::invalid_argument& e) {
            throw FlagError(std::string("--spectrum: ") + e.what());
        }
    }
    if (integrator->is_aov()) layout = FilmLayout::aov();
    std::string filter_name = o.filter.empty() ? st.filter : (o.filter == "triangle" ? "tent" : o.filter);
    float radius = st.filter_radius;
    if (!o.filter.empty() && o.filter != desc.filter.type) radius = 0;  // that filter's default
    if (o.filter_radius) radius = *o.filter_radius;
    try {
        job->filter = make_filter(filter_name, radius, st.filter_sigma);
    } catch (const std::invalid_argument& e) {
        throw FlagError(std::string(o.filter_radius ? "--filter-radius: " : "--filter: ") +
                        e.what());
    }

    // ---- region of the image to produce ----
    IntRect& region = job->region;
    region = IntRect{0, 0, width, height};
    if (st.has_crop) {
        const float* c = st.crop_window;  // pbrt: x0 x1 y0 y1 in NDC, pixel bounds by ceil
        region = IntRect{int(std::ceil(width * c[0])), int(std::ceil(height * c[2])),
                         int(std::ceil(width * c[1])), int(std::ceil(height * c[3]))}
                     .intersect(region);
    }
    if (!o.crop.empty()) {
        const auto v = parse_ints("--crop", o.crop, ',', 4);
        region = IntRect{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
        if (region.empty() || !(IntRect{0, 0, width, height}.intersect(region) == region))
            throw FlagError("--crop: " + o.crop + " is empty or not inside the " +
                            std::to_string(width) + "x" + std::to_string(height) + " image");
    }
    if (!o.pixel.empty()) {
        const auto v = parse_ints("--pixel", o.pixel, ',', 2);
        region = IntRect{int(v[0]), int(v[1]), int(v[0]) + 1, int(v[1]) + 1};
        if (!(IntRect{0, 0, width, height}.intersect(region) == region))
            throw FlagError("--pixel: " + o.pixel + " is not inside the image");
    }
    uint64_t& sample_begin = job->sample_begin;
    uint64_t& sample_end = job->sample_end;
    sample_begin = 0;
    sample_end = spp;
    // -o NAME.tspart without --sample-range: a partial of every sample, 0:spp (a region of a
    // split render, assembled by `tessera merge --regions`; the only partial an adaptive render
    // writes).
    const bool whole_partial = o.sample_range.empty() && lower_extension(o.output) == ".tspart";
    if (whole_partial && spp == 0)
        throw FlagError("-o/--output: " + o.output + ": a partial needs a sample count (--spp > 0)");
    const bool partial = job->partial = !o.sample_range.empty() || whole_partial;
    if (!o.sample_range.empty()) {
        const auto v = parse_ints("--sample-range", o.sample_range, ':', 2);
        if (v[0] < 0 || v[1] <= v[0])
            throw FlagError("--sample-range: need 0 <= A < B, got \"" + o.sample_range + "\"");
        sample_begin = uint64_t(v[0]);
        sample_end = uint64_t(v[1]);
    }
    job->unlimited = spp == 0 && !partial;

    // ---- adaptive sampling (README "Adaptive sampling") ----
    const bool adaptive_flags = o.adaptive_threshold || o.adaptive_min_spp || o.adaptive_step;
    if (adaptive_flags && !o.adaptive && !st.adaptive)
        throw FlagError(std::string(o.adaptive_threshold ? "--adaptive-threshold"
                                    : o.adaptive_min_spp ? "--adaptive-min-spp"
                                                         : "--adaptive-step") +
                        " needs --adaptive");
    // --adaptive=false turns a scene's "bool adaptive" off; not given, the scene decides.
    const bool adaptive_given =
        std::find(o.given.begin(), o.given.end(), "adaptive") != o.given.end();
    job->adaptive = adaptive_given ? o.adaptive : (o.adaptive || st.adaptive);
    if (job->adaptive) {
        const std::string flag = o.adaptive ? "--adaptive" : "the Sampler's \"bool adaptive\"";
        if (!o.sample_range.empty())
            throw FlagError("--sample-range cannot be combined with " + flag +
                            ": a pixel's later samples depend on the decisions taken on its "
                            "earlier ones, so an adaptive render cannot be split by sample range; "
                            "split it by region instead (--crop with -o NAME.tspart, assembled "
                            "by tessera merge --regions, or tessera slurm submit --split regions)");
        if (o.sampler == "stochastic")
            throw FlagError(flag + " needs the tiled sampler (--sampler stochastic given)");
        AdaptiveParams& a = job->adaptive_params;
        a.threshold = o.adaptive_threshold.value_or(st.adaptive_threshold > 0 ? st.adaptive_threshold : 0.01);
        if (!(a.threshold > 0) || !std::isfinite(a.threshold) || a.threshold >= 1)
            throw FlagError(fmt::format("--adaptive-threshold: must be in (0, 1), got {}",
                                        a.threshold));
        a.min_spp = o.adaptive_min_spp.value_or(st.adaptive_min_spp > 0
                                                    ? st.adaptive_min_spp
                                                    : AdaptiveParams::default_min_spp(a.threshold));
        if (a.min_spp < 2)
            throw FlagError(fmt::format("--adaptive-min-spp: must be >= 2 (a variance needs two "
                                        "samples), got {}",
                                        a.min_spp));
        a.step = o.adaptive_step.value_or(st.adaptive_step > 0 ? st.adaptive_step : 16);
        if (a.step < 1) throw FlagError("--adaptive-step: must be >= 1, got 0");
    }

    try {
        job->splatter =
            std::make_unique<Splatter>(layout, *job->filter, IntRect{0, 0, width, height});
    } catch (const std::invalid_argument& e) {
        throw FlagError(std::string(o.filter_radius ? "--filter-radius: " : "--filter: ") +
                        e.what());
    }
    // Before the BVH build and any allocation that scales with the image or the threads.
    check_resources(*job, o);
    finish_scene(built, width, height, spp);
    job->source = std::make_unique<RenderSource>(*built.scene, *integrator, job->seed,
                                                 st.imaging_ratio);
    job->scene_hash = scene_hash(desc);
    return job;
}

SamplerOptions sampler_options(const RenderCommandOptions& o, const RenderJob& job) {
    SamplerOptions so;
    so.kind = o.sampler == "stochastic" ? SamplerOptions::Kind::kStochastic
                                        : SamplerOptions::Kind::kTiled;
    so.threads = job.threads;
    so.tile_size = o.tile_size;
    so.tile_multiplier = o.tile_multiplier;
    so.queues = o.render_queues == "per-thread" ? SamplerOptions::Queues::kPerThread
                                                : SamplerOptions::Queues::kShared;
    so.sample_begin = job.sample_begin;
    so.sample_end = job.unlimited ? job.sample_begin + 1 : job.sample_end;
    so.unlimited = job.unlimited;
    so.adaptive = job.adaptive;
    so.adaptive_params = job.adaptive_params;
    return so;
}

}  // namespace tessera
