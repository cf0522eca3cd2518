// Everything one render needs, resolved from the scene file and the command-line flags (flags
// override the file): scene, integrator, film layout, filter, region, sample range, seed.
// Shared by `tessera render` and the in-process golden/statistical tests.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "app/render_command.h"
#include "app/render_source.h"
#include "film/accum_buffer.h"
#include "film/film_layout.h"
#include "film/filter.h"
#include "film/pixel_stats.h"
#include "film/splatter.h"
#include "render/image_sampler.h"
#include "scene/scene_builder.h"
#include "scene/scene_desc.h"

namespace tessera {

/// A command-line problem: the message names the flag.
struct FlagError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct RenderJob {
    SceneDesc desc;
    BuiltScene built;
    IntegratorOptions integrator_options;
    std::unique_ptr<Integrator> integrator;
    std::unique_ptr<Filter> filter;
    FilmLayout layout;
    int width = 0, height = 0;
    int threads = 1;
    uint64_t spp = 0, seed = 0;
    IntRect region;                                ///< film region (crop / pixel / full)
    uint64_t sample_begin = 0, sample_end = 0;     ///< samples [begin, end) of every pixel
    bool partial = false;                          ///< --sample-range: write a partial file
    bool unlimited = false;                        ///< --spp 0
    bool adaptive = false;                         ///< --adaptive (spp is the maximum)
    AdaptiveParams adaptive_params;                ///< resolved threshold, minimum, step
    std::unique_ptr<RenderSource> source;
    std::unique_ptr<Splatter> splatter;
    std::string scene_hash;                        ///< FNV-1a of every scene file read
};

/// Parses and builds the scene and resolves the options. Throws SceneError (scene problems,
/// with file:line:col) or FlagError (naming the flag).
std::unique_ptr<RenderJob> make_render_job(const RenderCommandOptions& options);

/// The image sampler's settings for a job: the sampler, tile and queue flags of `options`, the
/// job's threads, sample range (one sample per round for --spp 0) and adaptive rule. What
/// `tessera render`, the in-process tests and the benchmarks all render with.
SamplerOptions sampler_options(const RenderCommandOptions& options, const RenderJob& job);

}  // namespace tessera
