// The render pipeline: scene → settings (flags override the file) → film → image sampler →
// EXR / PNG / partial / stats, with SIGINT/SIGTERM writing what is rendered before exiting.
#include "app/render_command.h"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "app/commands.h"
#include "app/render_job.h"
#include "film/exr_io.h"
#include "film/partial_file.h"
#include "film/png_io.h"
#include "film/splatter.h"
#include "render/image_sampler.h"
#include "scene/parser.h"
#include "scene/scene_builder.h"

namespace tessera {

namespace {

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

uint64_t fnv1a(const std::string& bytes, uint64_t h = 1469598103934665603ULL) {
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ULL;
    }
    return h;
}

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

void ignore_signal(int) {}

/// Blocks SIGINT/SIGTERM in the calling thread, so every thread created afterwards (Embree's
/// and TBB's included) inherits the mask and the signals wait for SignalWatcher. A disposition
/// of SIG_IGN inherited from a non-interactive shell is replaced, since an ignored signal is
/// discarded even while blocked.
void block_stop_signals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    signal(SIGINT, ignore_signal);
    signal(SIGTERM, ignore_signal);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

/// Turns SIGINT/SIGTERM (blocked by block_stop_signals) into a write-and-exit request.
class SignalWatcher {
public:
    explicit SignalWatcher(ImageSampler& sampler) : sampler_(sampler) {
        sigemptyset(&set_);
        sigaddset(&set_, SIGINT);
        sigaddset(&set_, SIGTERM);
        thread_ = std::thread([this] {
            while (!done_.load()) {
                timespec ts{0, 100'000'000};
                const int sig = sigtimedwait(&set_, nullptr, &ts);
                if (sig == SIGINT || sig == SIGTERM) {
                    signal_.store(sig);
                    sampler_.request(TaskType::kWriteExit);
                }
            }
        });
    }
    ~SignalWatcher() {
        done_.store(true);
        thread_.join();
    }
    int signal() const { return signal_.load(); }

private:
    ImageSampler& sampler_;
    sigset_t set_;
    std::thread thread_;
    std::atomic<bool> done_{false};
    std::atomic<int> signal_{0};
};

class Progress {
public:
    explicit Progress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO)) {}
    void update(uint64_t done, uint64_t total) {
        if (quiet_) return;
        const auto now = std::chrono::steady_clock::now();
        const double since = std::chrono::duration<double>(now - last_).count();
        if (since < (tty_ ? 0.25 : 5.0) && done != total) return;
        last_ = now;
        const double elapsed = std::chrono::duration<double>(now - start_).count();
        const double rate = elapsed > 0 ? double(done) / elapsed : 0;
        std::string line;
        if (total > 0) {
            const double frac = double(done) / double(total);
            const double eta = rate > 0 ? double(total - done) / rate : 0;
            if (tty_) {
                const int w = 30, filled = int(frac * w);
                line = fmt::format("\r[{}{}] {:5.1f}%  {:.3g} samples/s  ETA {:.0f}s ",
                                   std::string(size_t(filled), '#'), std::string(size_t(w - filled), '.'),
                                   100 * frac, rate, eta);
            } else {
                line = fmt::format("progress: {:.1f}% ({} samples, {:.3g} samples/s, ETA {:.0f}s)\n",
                                   100 * frac, done, rate, eta);
            }
        } else {
            line = tty_ ? fmt::format("\r{} samples  {:.3g} samples/s ", done, rate)
                        : fmt::format("progress: {} samples ({:.3g} samples/s)\n", done, rate);
        }
        std::cerr << line << std::flush;
        printed_ = true;
    }
    void finish() {
        if (printed_ && tty_) std::cerr << "\n";
    }

private:
    bool quiet_, tty_;
    bool printed_ = false;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point last_{};
};

void print_debug_sample(const RenderSource& source, const Splatter& splatter, int x, int y,
                        uint64_t s) {
    PathTrace trace;
    FilmSample fs;
    source.run(x, y, s, fs, &trace);
    for (const auto& l : trace.lines()) std::cout << l << "\n";
    const FilmLayout& layout = splatter.layout();
    std::vector<double> values(size_t(layout.value_channels()));
    layout.sample_values(fs, values.data());
    std::cout << "film values of this sample:";
    for (double v : values) std::cout << fmt::format(" {:.9g}", v);
    std::cout << "\n";
    // The splat: which pixels receive it, with which filter weight (from the same table).
    AccumBuffer probe(IntRect{x - splatter.border() - 1, y - splatter.border() - 1,
                              x + splatter.border() + 2, y + splatter.border() + 2}
                          .intersect(splatter.image()),
                      layout.channels());
    splatter.splat(fs, probe);
    const IntRect& r = probe.rect();
    for (int py = r.y0; py < r.y1; ++py)
        for (int px = r.x0; px < r.x1; ++px) {
            const int64_t w = probe.pixel(px, py)[layout.weight_channel()];
            if (w != 0)
                std::cout << fmt::format("splat to pixel ({}, {}): weight {:.9g}\n", px, py,
                                         from_fixed(w));
        }
}

}  // namespace

std::unique_ptr<RenderJob> make_render_job(const RenderCommandOptions& o) {
    auto job = std::make_unique<RenderJob>();
    ParseOptions po;
    job->desc = parse_scene_file(o.scene, po);
    SceneDesc& desc = job->desc;
    BuildOptions bo;
    bo.lenient = o.lenient;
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
    job->filter = make_filter(filter_name, radius, st.filter_sigma);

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
    const bool partial = job->partial = !o.sample_range.empty();
    if (partial) {
        const auto v = parse_ints("--sample-range", o.sample_range, ':', 2);
        if (v[0] < 0 || v[1] <= v[0])
            throw FlagError("--sample-range: need 0 <= A < B, got \"" + o.sample_range + "\"");
        sample_begin = uint64_t(v[0]);
        sample_end = uint64_t(v[1]);
    }
    job->unlimited = spp == 0 && !partial;

    finish_scene(built, width, height);
    job->source = std::make_unique<RenderSource>(*built.scene, *integrator, job->seed,
                                                 st.imaging_ratio);
    job->splatter = std::make_unique<Splatter>(layout, *job->filter, IntRect{0, 0, width, height});
    job->scene_hash = scene_hash(desc);
    return job;
}

namespace {

int render(const RenderCommandOptions& o) {
    std::unique_ptr<RenderJob> job = make_render_job(o);
    const RenderSource& source = *job->source;
    const Splatter& splatter = *job->splatter;
    const FilmLayout& layout = job->layout;
    const int width = job->width, height = job->height, threads = job->threads;
    const uint64_t seed = job->seed, sample_begin = job->sample_begin, sample_end = job->sample_end;
    const bool partial = job->partial, unlimited = job->unlimited;
    const Filter* filter = job->filter.get();
    const Integrator* integrator = job->integrator.get();
    const IntegratorOptions& io = job->integrator_options;
    const RenderSettings& st = job->built.settings;

    if (!o.debug_sample.empty()) {
        const auto v = parse_ints("--debug-sample", o.debug_sample, ',', 3);
        if (v[0] < 0 || v[1] < 0 || v[0] >= width || v[1] >= height || v[2] < 0)
            throw FlagError("--debug-sample: " + o.debug_sample + " is not a pixel of the image and a sample index >= 0");
        print_debug_sample(source, splatter, int(v[0]), int(v[1]), uint64_t(v[2]));
        return 0;
    }

    Film film(layout, width, height, job->region);
    const std::string& shash = job->scene_hash;
    auto& md = film.metadata();
    md["seed"] = std::to_string(seed);
    md["spp"] = unlimited ? "unlimited" : std::to_string(sample_end - sample_begin);
    md["sample_range"] = std::to_string(sample_begin) + ":" + (unlimited ? "" : std::to_string(sample_end));
    md["sampler"] = o.sampler;
    md["threads"] = std::to_string(threads);
    md["filter"] = fmt::format("{}:{}", filter->name(), filter->radius());
    md["integrator"] = fmt::format("{}:maxdepth={}", integrator->name(), io.max_depth);
    md["spectrum"] = layout.preset;
    md["scene"] = o.scene;
    md["scene_hash"] = shash;
    md["version"] = TESSERA_VERSION;

    std::string output = o.output.empty() ? (partial ? st.filename + ".tspart" : st.filename) : o.output;
    TonemapOptions tm;
    tm.exposure = o.exposure;
    tm.op = parse_tonemap_operator(o.tonemap);
    ExrOptions eo;
    eo.half = o.half;

    SamplerOptions so;
    so.kind = o.sampler == "stochastic" ? SamplerOptions::Kind::kStochastic : SamplerOptions::Kind::kTiled;
    so.threads = threads;
    so.tile_size = o.tile_size;
    so.tile_multiplier = o.tile_multiplier;
    so.sample_begin = sample_begin;
    so.sample_end = unlimited ? sample_begin + 1 : sample_end;
    so.unlimited = unlimited;

    auto write_outputs = [&](const Film& f, double seconds) {
        Film copy = f;  // metadata for this write
        copy.metadata()["render_seconds"] = fmt::format("{:.3f}", seconds);
        copy.metadata()["overflows"] = std::to_string(f.accum().overflows());
        if (partial) {
            PartialInfo pi;
            pi.scene_hash = shash;
            pi.seed = seed;
            pi.filter = copy.metadata()["filter"];
            pi.integrator = copy.metadata()["integrator"];
            pi.sample_begin = sample_begin;
            pi.sample_end = sample_end;
            pi.spp = sample_end - sample_begin;
            write_partial(output, copy, pi);
        } else {
            write_exr(output, copy, eo);
        }
        if (!o.png.empty()) write_png(o.png, copy, tm);
    };

    ImageSampler sampler;
    SignalWatcher signals(sampler);
    Progress progress(o.quiet);
    const auto t0 = std::chrono::steady_clock::now();
    auto seconds = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    SamplerHooks hooks;
    hooks.on_progress = [&](uint64_t done, uint64_t total) { progress.update(done, total); };
    hooks.on_write = [&](const Film& f, TaskType, const std::string&) { write_outputs(f, seconds()); };
    SamplerStats stats = sampler.run(source, splatter, film, so, hooks);
    progress.finish();
    if (!stats.stopped_early) write_outputs(film, stats.wall_seconds);

    if (stats.dropped > 0)
        std::cerr << fmt::format(
            "tessera: warning: {} non-finite sample(s) were dropped; the first: "
            "tessera render {} --debug-sample {},{},{}\n",
            stats.dropped, o.scene, stats.first_dropped.x, stats.first_dropped.y,
            stats.first_dropped.s);
    if (stats.overflows > 0)
        std::cerr << fmt::format("tessera: warning: {} fixed-point overflow(s) were clamped\n",
                                 stats.overflows);
    if (!o.stats_json.empty()) {
        std::ofstream js(o.stats_json);
        js << to_json(stats, {{"peak_rss_bytes", std::to_string(peak_rss_bytes())},
                              {"master_image_bytes", std::to_string(film.accum().bytes())},
                              {"width", std::to_string(width)},
                              {"height", std::to_string(height)},
                              {"channels", std::to_string(layout.channels())},
                              {"spp", std::to_string(sample_end - sample_begin)},
                              {"scene", json_quote(o.scene)}})
           << "\n";
        if (!js) throw std::runtime_error("cannot write " + o.stats_json);
    }
    if (!o.quiet) {
        std::cerr << fmt::format("rendered {} samples in {:.2f} s ({:.4g} samples/s, {} threads, {})\n",
                                 stats.samples, stats.wall_seconds, stats.samples_per_second,
                                 threads, o.sampler);
        std::cerr << "wrote " << output << (o.png.empty() ? "" : " and " + o.png) << "\n";
    }
    if (signals.signal() == SIGINT) return 130;
    if (signals.signal() == SIGTERM) return 143;
    return 0;
}

}  // namespace

int run_render_command(const RenderCommandOptions& o) {
    block_stop_signals();
    try {
        return render(o);
    } catch (const SceneError& e) {
        std::cerr << e.what() << "\n";
        return 2;
    } catch (const FlagError& e) {
        std::cerr << "tessera render: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "tessera render: error: " << e.what() << "\n";
        return 2;
    }
}

int run_merge_command(const MergeCommandOptions& o) {
    try {
        std::vector<PartialFile> parts;
        for (const auto& p : o.parts) parts.push_back(read_partial(p));
        PartialFile merged = merge_partial_files(parts);
        const std::string& out = o.output;
        if (out.size() > 7 && out.substr(out.size() - 7) == ".tspart")
            write_partial(out, merged.film, merged.info);
        else
            write_exr(out, merged.film);
        if (!o.png.empty()) write_png(o.png, merged.film);
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "tessera merge: error: " << e.what() << "\n";
        return 2;
    }
}

int run_hash_command(const HashCommandOptions& o) {
    try {
        const ImageData img = read_image(o.image);
        IntRect w{img.x0, img.y0, img.x0 + img.width, img.y0 + img.height};
        if (!o.window.empty()) {
            const auto v = parse_ints("--window", o.window, ',', 4);
            const IntRect want{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
            if (want.empty() || !(w.intersect(want) == want))
                throw FlagError("--window: " + o.window + " is not inside the data window of " +
                                o.image);
            w = want;
        }
        uint64_t h = 1469598103934665603ULL;
        for (const auto& c : img.channels) h = fnv1a(c + '\0', h);
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x)
                for (size_t c = 0; c < img.channels.size(); ++c) {
                    const float f = img.value(x, y, int(c));
                    h = fnv1a(std::string(reinterpret_cast<const char*>(&f), sizeof f), h);
                }
        std::cout << fmt::format("{:016x}", h) << "\n";
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "tessera hash: error: " << e.what() << "\n";
        return 2;
    }
}

Command add_render_command(CLI::App& app) {
    auto opts = std::make_shared<RenderCommandOptions>();
    RenderCommandOptions& r = *opts;
    CLI::App* render = app.add_subcommand("render", "Render a pbrt-v4 scene to a spectral EXR");
    render->add_option("scene", r.scene, "Scene file (pbrt-v4 format)")->required();
    render->add_option("-o,--output", r.output,
                       "Output EXR (default: the Film's filename); with --sample-range, the partial file");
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
    render->add_option("--filter", r.filter, "box | tent | gaussian | mitchell (default: the scene's)")
        ->check(CLI::IsMember({"box", "tent", "triangle", "gaussian", "mitchell"}));
    render->add_option("--filter-radius", r.filter_radius, "Filter radius in pixels")
        ->check(CLI::PositiveNumber);
    render->add_option("--crop", r.crop, "Render only pixels [x0,x1) x [y0,y1): x0,y0,x1,y1");
    render->add_option("--pixel", r.pixel, "Render only pixel x,y");
    render->add_option("--sample-range", r.sample_range,
                       "Render samples [A,B) of every pixel into a partial file (merge with `tessera merge`)");
    render->add_option("--debug-sample", r.debug_sample,
                       "Re-run sample s of pixel (x,y) and print its path: x,y,s");
    render->add_option("--stats-json", r.stats_json, "Write render statistics as JSON");
    render->add_option("--exposure", r.exposure, "PNG exposure in stops (default 0)");
    render->add_option("--tonemap", r.tonemap, "PNG tonemap operator: clamp | reinhard | filmic")
        ->check(CLI::IsMember({"clamp", "reinhard", "filmic"}));
    render->add_flag("--half", r.half, "Write half-float EXR channels");
    render->add_flag("--lenient", r.lenient, "Unsupported scene parameters are warnings, not errors");
    render->add_flag("-q,--quiet", r.quiet, "No progress or summary output");
    return {render, [opts] { return run_render_command(*opts); }};
}

Command add_merge_command(CLI::App& app) {
    auto opts = std::make_shared<MergeCommandOptions>();
    MergeCommandOptions& m = *opts;
    CLI::App* merge = app.add_subcommand("merge", "Exactly merge partial renders of disjoint sample ranges");
    merge->add_option("parts", m.parts, "Partial files (from render --sample-range)")->required();
    merge->add_option("-o,--output", m.output, "Output EXR, or a partial file if it ends in .tspart")
        ->required();
    merge->add_option("--png", m.png, "Also write a tonemapped sRGB PNG");
    return {merge, [opts] { return run_merge_command(*opts); }};
}

Command add_hash_command(CLI::App& app) {
    auto opts = std::make_shared<HashCommandOptions>();
    HashCommandOptions& h = *opts;
    CLI::App* hash = app.add_subcommand("hash", "Print a hash of an image's pixel data (for tests and CI)");
    hash->add_option("image", h.image, "Image file (EXR, PNG, ...)")->required();
    hash->add_option("--window", h.window, "Only pixels [x0,x1) x [y0,y1): x0,y0,x1,y1");
    return {hash, [opts] { return run_hash_command(*opts); }};
}

}  // namespace tessera
