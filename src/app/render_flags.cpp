// The render command's flags: CLI11 definitions of `tessera render`, the parse of list-valued
// flags, options as key=value for checkpoints, and the -o name check.
#include "app/render_flags.h"

#include <cctype>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "app/commands.h"
#include "app/render_job.h"

namespace tessera {

std::vector<long long> parse_ints(const std::string& flag, const std::string& text, char sep,
                                  size_t count) {
    std::vector<long long> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, sep)) {
        try {
            size_t pos = 0;
            const long long x = std::stoll(item, &pos);
            if (pos != item.size()) throw std::invalid_argument(item);
            v.push_back(x);
        } catch (const std::exception&) {
            throw FlagError(flag + ": \"" + text + "\" is not a list of " + std::to_string(count) +
                            " integers separated by '" + sep + "'");
        }
    }
    if (v.size() != count)
        throw FlagError(flag + ": expected " + std::to_string(count) + " integers separated by '" +
                        sep + "', got \"" + text + "\"");
    return v;
}

std::map<std::string, std::string> option_map(const RenderCommandOptions& o) {
    std::map<std::string, std::string> m;
    auto opt_u64 = [](const std::optional<uint64_t>& v) { return v ? std::to_string(*v) : ""; };
    m["scene"] = o.scene;
    m["output"] = o.output;
    m["png"] = o.png;
    m["spp"] = opt_u64(o.spp);
    m["seed"] = opt_u64(o.seed);
    m["threads"] = o.threads ? std::to_string(*o.threads) : "";
    m["resolution"] = o.resolution;
    m["spectrum"] = o.spectrum;
    m["integrator"] = o.integrator;
    m["maxdepth"] = o.max_depth ? std::to_string(*o.max_depth) : "";
    m["sampler"] = o.sampler;
    m["tile-size"] = std::to_string(o.tile_size);
    m["tile-multiplier"] = fmt::format("{:.17g}", o.tile_multiplier);
    m["render-queues"] = o.render_queues;
    m["filter"] = o.filter;
    m["filter-radius"] = o.filter_radius ? fmt::format("{:.9g}", *o.filter_radius) : "";
    m["crop"] = o.crop;
    m["pixel"] = o.pixel;
    m["sample-range"] = o.sample_range;
    m["adaptive"] = o.adaptive ? "1" : "0";
    m["adaptive-threshold"] = o.adaptive_threshold ? fmt::format("{:.17g}", *o.adaptive_threshold) : "";
    m["adaptive-min-spp"] = opt_u64(o.adaptive_min_spp);
    m["adaptive-step"] = opt_u64(o.adaptive_step);
    m["exposure"] = fmt::format("{:.9g}", o.exposure);
    m["tonemap"] = o.tonemap;
    m["half"] = o.half ? "1" : "0";
    m["lenient"] = o.lenient ? "1" : "0";
    m["checkpoint"] = o.checkpoint;
    m["checkpoint-every"] = fmt::format("{:.17g}", o.checkpoint_every);
    return m;
}

void apply_option(RenderCommandOptions& o, const std::string& k, const std::string& v) {
    auto u64 = [&]() -> std::optional<uint64_t> {
        if (v.empty()) return std::nullopt;
        return std::stoull(v);
    };
    if (k == "scene") o.scene = v;
    else if (k == "output") o.output = v;
    else if (k == "png") o.png = v;
    else if (k == "spp") o.spp = u64();
    else if (k == "seed") o.seed = u64();
    else if (k == "threads")
        o.threads = v.empty() ? std::nullopt : std::optional<int>(std::stoi(v));
    else if (k == "resolution") o.resolution = v;
    else if (k == "spectrum") o.spectrum = v;
    else if (k == "integrator") o.integrator = v;
    else if (k == "maxdepth")
        o.max_depth = v.empty() ? std::nullopt : std::optional<int>(std::stoi(v));
    else if (k == "sampler") o.sampler = v;
    else if (k == "tile-size") o.tile_size = std::stoi(v);
    else if (k == "tile-multiplier") o.tile_multiplier = std::stod(v);
    else if (k == "render-queues") o.render_queues = v;
    else if (k == "filter") o.filter = v;
    else if (k == "filter-radius")
        o.filter_radius = v.empty() ? std::nullopt : std::optional<float>(std::stof(v));
    else if (k == "crop") o.crop = v;
    else if (k == "pixel") o.pixel = v;
    else if (k == "sample-range") o.sample_range = v;
    else if (k == "adaptive") o.adaptive = v == "1";
    else if (k == "adaptive-threshold")
        o.adaptive_threshold = v.empty() ? std::nullopt : std::optional<double>(std::stod(v));
    else if (k == "adaptive-min-spp") o.adaptive_min_spp = u64();
    else if (k == "adaptive-step") o.adaptive_step = u64();
    else if (k == "exposure") o.exposure = std::stof(v);
    else if (k == "tonemap") o.tonemap = v;
    else if (k == "half") o.half = v == "1";
    else if (k == "lenient") o.lenient = v == "1";
    else if (k == "checkpoint") o.checkpoint = v;
    else if (k == "checkpoint-every") o.checkpoint_every = std::stod(v);
}

std::string replace_extension(const std::string& path, const std::string& ext) {
    const size_t slash = path.find_last_of('/');
    const size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + ext;
    return path.substr(0, dot) + ext;
}

std::string lower_extension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

void check_output_flag(const RenderCommandOptions& o) {
    if (o.output.empty()) return;
    const std::string e = lower_extension(o.output);
    if (e == ".exr" || e == ".tspart") return;
    throw FlagError("-o/--output: " + o.output + ": Tessera writes spectral OpenEXR images, so the "
                    "name must end in .exr (or .tspart for a partial: of --sample-range, else of every sample)" +
                    (e == ".png" ? "; use --png " + o.output + " for a tonemapped PNG" : ""));
}

void add_render_flags(CLI::App* render, RenderCommandOptions& r) {
    render->add_option("scene", r.scene, "Scene file (pbrt-v4 format; optional with --resume)");
    render->add_option("-o,--output", r.output,
                       "Output EXR (default: the Film's filename), or NAME.tspart: a partial file (of --sample-range, else of every sample: a --crop region for merge --regions)");
    render->add_option("--png", r.png, "Also write a tonemapped sRGB PNG");
    render->add_option("--spp", r.spp, "Samples per pixel (0 = until stopped)");
    render->add_option("--seed", r.seed, "Seed of the counter-based random stream (overrides the file)");
    render->add_option("--threads", r.threads, "Render threads (default: hardware threads)")
        ->check(CLI::PositiveNumber);
    render->add_option("--resolution", r.resolution, "Image size WxH (overrides the Film)");
    render->add_option("--spectrum", r.spectrum,
                       "Film bands: s8v (380-700/40nm), s11e (340-780/40nm), s18v (380-740/20nm, "
                       "default), s46e (360-820/10nm)");
    render->add_option("--integrator", r.integrator, "path | direct | albedo | normal | depth");
    render->add_option("--maxdepth", r.max_depth, "Maximum path depth (overrides the Integrator)");
    render->add_option("--sampler", r.sampler, "tiled (default) | stochastic")
        ->check(CLI::IsMember({"tiled", "stochastic"}));
    render->add_option("--tile-size", r.tile_size, "Render window edge in pixels (default 32)")
        ->check(CLI::PositiveNumber);
    render->add_option("--tile-multiplier", r.tile_multiplier,
                       "Tiles = ceil(threads x multiplier) (default 1.5)")
        ->check(CLI::PositiveNumber);
    render->add_option("--render-queues", r.render_queues,
                       "Render task queues: shared (default; one locked queue) | per-thread "
                       "(a queue per thread, idle threads steal); the image is the same")
        ->check(CLI::IsMember({"shared", "per-thread"}));
    render->add_option("--filter", r.filter, "box | tent | gaussian | mitchell (default: the scene's)")
        ->check(CLI::IsMember({"box", "tent", "triangle", "gaussian", "mitchell"}));
    render->add_option("--filter-radius", r.filter_radius, "Filter radius in pixels")
        ->check(CLI::PositiveNumber);
    render->add_option("--crop", r.crop, "Render only pixels [x0,x1) x [y0,y1): x0,y0,x1,y1");
    render->add_option("--pixel", r.pixel, "Render only pixel x,y");
    render->add_option("--sample-range", r.sample_range,
                       "Render samples [A,B) of every pixel into a partial file (merge with `tessera merge`)");
    render->add_flag("--adaptive", r.adaptive,
                     "Adaptive sampling (tiled sampler): each pixel stops once its own samples "
                     "say it has converged; --spp is the maximum");
    render->add_option("--adaptive-threshold", r.adaptive_threshold,
                       "Noise threshold E, as Cycles' adaptive_threshold (default 0.01)");
    render->add_option("--adaptive-min-spp", r.adaptive_min_spp,
                       "Samples before the first decision (default max(4, ceil(16/E^0.3)), "
                       "Cycles' automatic minimum)");
    render->add_option("--adaptive-step", r.adaptive_step,
                       "Samples between decisions (default 16)");
    render->add_option("--debug-sample", r.debug_sample,
                       "Re-run sample s of pixel (x,y) and print its path: x,y,s");
    render->add_option("--stats-json", r.stats_json, "Write render statistics as JSON");
    render->add_option("--exposure", r.exposure, "PNG exposure in stops (default 0)");
    render->add_option("--tonemap", r.tonemap, "PNG tonemap operator: clamp | reinhard | filmic")
        ->check(CLI::IsMember({"clamp", "reinhard", "filmic"}));
    render->add_flag("--half", r.half, "Write half-float EXR channels");
    render->add_flag("--lenient", r.lenient, "Unsupported scene parameters are warnings, not errors");
    render->add_flag("-q,--quiet", r.quiet, "No progress or summary output");
    render->add_option("--checkpoint", r.checkpoint,
                       "Write the exact render state here periodically and on every stop");
    render->add_option("--checkpoint-every", r.checkpoint_every,
                       "Seconds between checkpoints (default 300)");
    render->add_option("--resume", r.resume,
                       "Continue a checkpoint (its options; flags given here override them)");
    render->add_option("--tev", r.tev, "Live view in tev at HOST:PORT (default 127.0.0.1:14158)")
        ->expected(0, 1)
        ->default_str("");
}

std::vector<std::string> given_flags(const CLI::App* render) {
    std::vector<std::string> given;
    for (const CLI::Option* opt : render->get_options()) {
        if (opt->count() > 0 && !opt->get_lnames().empty())
            given.push_back(opt->get_lnames().front());
    }
    return given;
}

Command add_render_command(CLI::App& app) {
    auto opts = std::make_shared<RenderCommandOptions>();
    CLI::App* render = app.add_subcommand("render", "Render a pbrt-v4 scene to a spectral EXR");
    add_render_flags(render, *opts);
    return {render, [opts, render] {
                opts->given = given_flags(render);
                return run_render_command(*opts);
            }};
}

}  // namespace tessera
