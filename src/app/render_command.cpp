// The render pipeline: scene → settings (flags override the file) → film → image sampler →
// EXR / PNG / partial / stats, with SIGINT/SIGTERM writing what is rendered before exiting.
#include "app/render_command.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "app/checkpoint_io.h"
#include "app/control_server.h"
#include "app/render_flags.h"
#include "app/render_job.h"
#include "app/resource_check.h"
#include "app/stop_signals.h"
#include "film/exr_io.h"
#include "film/partial_file.h"
#include "film/png_io.h"
#include "film/splatter.h"
#include "ipc/render_registry.h"
#include "ipc/terminal.h"
#include "ipc/tev_client.h"
#include "render/image_sampler.h"

namespace tessera {

namespace {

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

/// Live numbers for `ctl status` / `ctl list`, written by the merge thread, read by others.
struct LiveStatus {
    std::atomic<uint64_t> samples_done{0}, samples_total{0}, spp_done{0};
    std::atomic<double> rate{0}, eta{-1}, elapsed{0};
};

int render(const RenderCommandOptions& cmdline) {
    // ---- resume: the checkpoint's options, overridden by the flags given now ----
    RenderCommandOptions o = cmdline;
    std::optional<Checkpoint> ck;
    if (!cmdline.resume.empty()) {
        ck = read_checkpoint(cmdline.resume);
        RenderCommandOptions merged;
        for (const auto& [k, v] : ck->options) apply_option(merged, k, v);
        const auto now = option_map(cmdline);
        for (const std::string& k : cmdline.given)
            if (now.count(k)) apply_option(merged, k, now.at(k));
        if (!cmdline.scene.empty()) merged.scene = cmdline.scene;
        merged.quiet = cmdline.quiet;
        merged.tev = cmdline.tev;
        merged.stats_json = cmdline.stats_json;
        merged.resume = cmdline.resume;
        if (merged.checkpoint.empty()) merged.checkpoint = cmdline.resume;
        o = merged;
    }
    if (o.scene.empty()) throw FlagError("a scene file is required (or --resume CHECKPOINT)");
    check_output_flag(o);
    // Every file a render writes goes to a directory that takes it, checked before the scene is
    // even read: a render must not run for an hour and then find nowhere to put its image.
    for (const auto& [flag, path] : {std::pair<const char*, const std::string&>{"-o/--output", o.output},
                                     {"--png", o.png},
                                     {"--checkpoint", o.checkpoint},
                                     {"--stats-json", o.stats_json}}) {
        if (path.empty()) continue;
        const std::string why = output_path_problem(path);
        if (!why.empty())
            throw FlagError(std::string(flag) + ": " + path + ": " + why +
                            "; refused before rendering");
    }
    if (!(o.checkpoint_every > 0))
        throw FlagError("--checkpoint-every: must be > 0 seconds");
    if ((!o.checkpoint.empty() || ck) && o.sampler == "stochastic")
        throw FlagError("--checkpoint/--resume need the tiled sampler: the stochastic sampler "
                        "keeps no per-window sample counts");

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
        // Pixels up to the filter border outside the image are sampled too (their splats reach
        // the edge pixels), so their samples can be re-run as well.
        const IntRect sampled = IntRect{0, 0, width, height}.expanded(splatter.border());
        if (!sampled.contains(int(v[0]), int(v[1])) || v[2] < 0)
            throw FlagError(fmt::format("--debug-sample: {} is not a sampled pixel (x in [{}, {}), "
                                        "y in [{}, {}): the image and its filter border) and a "
                                        "sample index >= 0",
                                        o.debug_sample, sampled.x0, sampled.x1, sampled.y0,
                                        sampled.y1));
        print_debug_sample(source, splatter, int(v[0]), int(v[1]), uint64_t(v[2]));
        if (job->adaptive && !unlimited) {
            // Whether the adaptive render takes this sample at all: the pixel's own rule, replayed.
            const PixelStat p = adaptive_pixel(source, layout, int(v[0]), int(v[1]),
                                               sample_end - sample_begin, job->adaptive_params);
            std::cout << fmt::format(
                "adaptive: pixel {},{} takes {} of at most {} samples ({}; error {:.6g}); sample "
                "{} is {}\n",
                v[0], v[1], p.n, sample_end - sample_begin,
                p.active ? "runs to the maximum" : "stopped at a decision point",
                pixel_error(p), v[2], uint64_t(v[2]) < p.n ? "taken" : "NOT taken");
        }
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
    if (!st.integrator_substituted_from.empty())
        md["integrator_substituted"] = st.integrator_substituted_from + " -> " + integrator->name();
    md["spectrum"] = layout.preset;
    md["scene"] = o.scene;
    md["scene_hash"] = shash;
    md["version"] = TESSERA_VERSION;
    const std::map<std::string, std::string> identity = picture_identity(*job, film, o);

    // The Film's filename, when -o is not given: pbrt-v4 picks the format by extension. Tessera's
    // image is always the spectral EXR, so a non-EXR name gets the EXR beside it (same stem), and
    // a .png name also gets the tonemapped PNG pbrt would write there.
    std::string output = o.output;
    if (output.empty()) {
        const std::string e = lower_extension(st.filename);
        output = e == ".exr" ? st.filename : replace_extension(st.filename, ".exr");
        if (e == ".png" && o.png.empty() && !partial) o.png = st.filename;
        if (e != ".exr" && e != ".png" && !o.quiet)
            std::cerr << "tessera: warning: Film \"filename\" " << st.filename
                      << " is not an EXR; writing " << output << "\n";
        if (partial) output += ".tspart";
        const std::string why = output_path_problem(output);
        if (!why.empty()) {
            const std::string msg = "cannot write " + output + ": " + why +
                                    "; refused before rendering (or give -o)";
            if (const Param* p = job->desc.film.params.find("filename"))
                job->desc.film.params.fail(*p, msg);
            throw FlagError("Film \"filename\" (default " + st.filename + "): " + msg);
        }
    }
    TonemapOptions tm;
    tm.exposure = o.exposure;
    tm.op = parse_tonemap_operator(o.tonemap);
    ExrOptions eo;
    eo.half = o.half;

    SamplerOptions so = sampler_options(o, *job);
    if (job->adaptive) {
        const AdaptiveParams& a = job->adaptive_params;
        md["adaptive"] = fmt::format("threshold={:.9g},min_spp={},step={}", a.threshold, a.min_spp,
                                     a.step);
    }

    if (ck) {
        // Refuse anything that would make the continued sums a different picture.
        std::vector<std::pair<std::string, std::string>> checks(identity.begin(), identity.end());
        std::stable_partition(checks.begin(), checks.end(),
                              [](const auto& kv) { return kv.first == "scene_hash"; });
        for (const auto& [k, v] : checks) {
            const auto it = ck->identity.find(k);
            const std::string was = it == ck->identity.end() ? "(none)" : it->second;
            if (was != v)
                throw FlagError(fmt::format(
                    "--resume: {} does not belong to this render: its {} is {}, this render's "
                    "is {}{}",
                    o.resume, k, was, v,
                    k == "scene_hash" ? " (another scene, or the scene file changed)" : ""));
        }
        const std::vector<IntRect> windows = make_windows(sample_area(film, splatter), o.tile_size);
        if (ck->windows.size() != windows.size() || !(ck->file.film.region() == film.region()) ||
            ck->file.film.layout().channels() != layout.channels())
            throw FlagError("--resume: " + o.resume + " has another window or channel layout");
        const uint64_t have = *std::max_element(ck->windows.begin(), ck->windows.end());
        if (!unlimited && have > sample_end - sample_begin)
            throw FlagError(fmt::format("--resume: {} already holds {} spp in some windows, more "
                                        "than the {} asked for",
                                        o.resume, have, sample_end - sample_begin));
        film.accum() = ck->file.film.accum();
        so.window_start = ck->windows;
        if (job->adaptive != ck->adaptive)
            throw FlagError("--resume: " + o.resume + (job->adaptive ? " is not" : " is") +
                            " an adaptive render's checkpoint; --adaptive must match it");
        if (job->adaptive) {
            film.pixel_stats() = ck->file.film.pixel_stats();
            if (!(film.pixel_stats().rect() == sample_area(film, splatter)))
                throw FlagError("--resume: " + o.resume + " has another adaptive sample area");
        }
    }

    ImageSampler sampler;
    LiveStatus live;
    const pid_t pid = getpid();
    const std::string checkpoint_on_stop =
        so.kind == SamplerOptions::Kind::kTiled
            ? (o.checkpoint.empty() ? output + ".checkpoint" : o.checkpoint)
            : "";

    auto write_outputs = [&](const Film& f, double seconds, const std::string& exr_path,
                             const std::string& png_path) {
        // f is always `film` (the sampler's hooks hand it back): set this write's metadata on it
        // in place, so writing never copies the master image (3.3 GB at 4K with s46e).
        Film& copy = film;
        (void)f;
        copy.metadata()["render_seconds"] = fmt::format("{:.3f}", seconds);
        // Samples per pixel this image actually holds (a snapshot of a running render holds
        // fewer than the target): the least any render window has merged.
        const std::vector<uint64_t>& held = sampler.window_samples();
        copy.metadata()["spp_done"] =
            held.empty() ? copy.metadata()["spp"]
                         : std::to_string(*std::min_element(held.begin(), held.end()));
        copy.metadata()["overflows"] = std::to_string(f.accum().overflows());
        if (partial) {
            PartialInfo pi;
            pi.scene_hash = shash;
            pi.seed = seed;
            pi.filter = copy.metadata()["filter"];
            pi.integrator = copy.metadata()["integrator"];
            pi.sample_begin = sample_begin;
            pi.sample_end = sample_end;
            pi.spp = sample_end - sample_begin;  // adaptive: the maximum (the film has the counts)
            if (job->adaptive) pi.adaptive = identity.at("adaptive");
            write_partial(exr_path, copy, pi);
        } else {
            write_exr(exr_path, copy, eo);
        }
        if (!png_path.empty()) write_png(png_path, copy, tm);
    };
    // Merge thread (or after run()): the raw sums with the per-window counts they hold.
    auto write_checkpoint = [&](const Film& f, const std::string& path) {
        if (path.empty() || so.kind != SamplerOptions::Kind::kTiled) return;
        const std::vector<uint64_t>& counts = sampler.window_samples();
        PartialInfo pi;
        pi.scene_hash = shash;
        pi.seed = seed;
        pi.filter = f.metadata().at("filter");
        pi.integrator = f.metadata().at("integrator");
        pi.sample_begin = sample_begin;
        pi.sample_end = unlimited ? 0 : sample_end;
        pi.spp = counts.empty() ? 0 : *std::min_element(counts.begin(), counts.end());
        pi.extra = checkpoint_extra(o, identity, counts);
        if (so.adaptive) pi.adaptive = identity.at("adaptive");  // the statistics go with the film
        write_partial(path, f, pi);  // temp file + rename: a crash keeps the previous one
    };

    // The final image where asked or, when that write fails anyway (disk full, directory removed
    // during the render), beside the checkpoint, in $TMPDIR or /tmp, and failing that the
    // checkpoint there: a finished render is never lost. Never throws; `rescued` says where.
    std::string rescued;
    auto write_final = [&](double secs) {
        try {
            write_outputs(film, secs, output, o.png);
            return;
        } catch (const std::exception& e) {
            std::cerr << "tessera render: error: " << e.what() << "\n";
        }
        namespace fs = std::filesystem;
        std::vector<std::string> dirs;
        if (!checkpoint_on_stop.empty())
            dirs.push_back(fs::path(checkpoint_on_stop).parent_path().string());
        if (const char* t = std::getenv("TMPDIR"); t && *t) dirs.push_back(t);
        dirs.push_back("/tmp");
        for (std::string& d : dirs)
            if (d.empty()) d = ".";
        const std::string tag = ".rescued-" + std::to_string(getpid());
        auto beside = [&](const std::string& dir, const std::string& name) {
            const fs::path n = fs::path(name).filename();
            return (fs::path(dir) / (n.stem().string() + tag + n.extension().string())).string();
        };
        std::vector<std::string> tried;
        for (const std::string& d : dirs) {
            if (std::find(tried.begin(), tried.end(), d) != tried.end()) continue;
            tried.push_back(d);
            const std::string exr = beside(d, output);
            const std::string png = o.png.empty() ? "" : beside(d, o.png);
            try {
                write_outputs(film, secs, exr, png);
                rescued = exr + (png.empty() ? "" : " and " + png);
                std::cerr << "tessera render: the image could not be written to " << output
                          << "; it is saved as " << rescued << " instead\n";
                return;
            } catch (const std::exception& e) {
                std::cerr << "tessera render: error: " << e.what() << "\n";
            }
        }
        for (const std::string& d : tried) {
            const std::string ck_path = beside(d, replace_extension(output, ".checkpoint"));
            try {
                write_checkpoint(film, ck_path);
                if (so.kind != SamplerOptions::Kind::kTiled) break;
                rescued = "checkpoint " + ck_path;
                std::cerr << "tessera render: no image could be written; the render is kept as "
                             "the checkpoint " << ck_path << " (tessera render --resume "
                          << ck_path << " -o NEW.exr writes it)\n";
                return;
            } catch (const std::exception& e) {
                std::cerr << "tessera render: error: " << e.what() << "\n";
            }
        }
        rescued = "nothing";
        std::cerr << "tessera render: error: the rendered image could not be saved anywhere\n";
    };

    const uint64_t target_spp = unlimited ? 0 : sample_end - sample_begin;
    auto status_text = [&] {
        return fmt::format(
            "pid {} scene {} spp {}/{} samples/s {:.4g} eta {} elapsed {:.1f}s output {}", pid,
            o.scene, live.spp_done.load(), unlimited ? "unlimited" : std::to_string(target_spp),
            live.rate.load(), live.eta.load() < 0 ? "-" : fmt::format("{:.0f}s", live.eta.load()),
            live.elapsed.load(), output);
    };
    ControlServer control(sampler, status_text);
    SignalWatcher signals(sampler);
    RenderEntry entry;
    entry.pid = pid;
    entry.start_time = control.start_time();
    entry.scene = o.scene;
    entry.output = output;
    entry.spp_target = target_spp;
    write_entry(entry);
    struct EntryGuard {
        pid_t pid;
        ~EntryGuard() { remove_entry(pid); }
    } entry_guard{pid};

    // ---- live view ----
    std::unique_ptr<TevClient> tev;
    TevEndpoint tev_endpoint;
    auto tev_connect = [&](const Film& f, const std::string& where) {
        tev_endpoint = parse_tev_endpoint(where.empty() ? tev_endpoint.str() : where);
        if (!tev) {
            const std::string name = std::filesystem::path(output).filename().string();
            // Adaptive renders add `active` (1 while the pixel still takes samples) and `spp`.
            std::vector<std::string> ch{"R", "G", "B"};
            if (so.adaptive) ch.insert(ch.end(), {"active", "spp"});
            tev = std::make_unique<TevClient>(name, f.region().width(), f.region().height(), ch);
        }
        tev->connect(tev_endpoint);
    };
    auto tev_send = [&](const Film& f, const IntRect& w) {
        if (!tev || w.empty()) return;
        std::vector<float> px;
        const PixelStatsBuffer& ps = f.pixel_stats();
        const bool adaptive_view = so.adaptive;
        px.reserve(size_t(w.width()) * size_t(w.height()) * (adaptive_view ? 5 : 3));
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x) {
                const Vec3d rgb = f.pixel_rgb(x, y);  // what film_readout writes as R, G, B
                px.push_back(float(rgb.x));
                px.push_back(float(rgb.y));
                px.push_back(float(rgb.z));
                if (adaptive_view) {
                    const bool in = ps.rect().contains(x, y);  // empty before the first run
                    px.push_back(in ? float(ps.at(x, y).active) : 1.0f);
                    px.push_back(in ? float(ps.at(x, y).n) : 0.0f);
                }
            }
        const IntRect& r = f.region();
        tev->update(w.x0 - r.x0, w.y0 - r.y0, w.width(), w.height(), std::move(px));
    };
    if (o.tev) {
        try {
            tev_endpoint = parse_tev_endpoint(*o.tev);
        } catch (const std::invalid_argument& e) {
            throw FlagError(std::string("--tev: ") + e.what());
        }
    }

    Progress progress(o.quiet);
    const auto t0 = std::chrono::steady_clock::now();
    auto seconds = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    auto last_checkpoint = std::chrono::steady_clock::now();
    auto last_registry = last_checkpoint;
    const uint64_t area_pixels = [&] {
        uint64_t a = 0;
        for (const IntRect& w : make_windows(sample_area(film, splatter), o.tile_size))
            a += uint64_t(w.width()) * uint64_t(w.height());
        return a;
    }();
    uint64_t samples_first = UINT64_MAX;  // progress count when this run started reporting
    std::atomic<bool> stop_by_user{false};

    SamplerHooks hooks;
    hooks.on_progress = [&](uint64_t done, uint64_t total) {
        progress.update(done, total);
        const double el = seconds();
        if (samples_first == UINT64_MAX) samples_first = done;
        const double rate = el > 0 ? double(done - std::min(done, samples_first)) / el : 0;
        live.samples_done.store(done);
        live.samples_total.store(total);
        live.rate.store(rate);
        live.elapsed.store(el);
        live.eta.store(total > 0 && rate > 0 ? double(total - std::min(total, done)) / rate : -1);
        const auto now = std::chrono::steady_clock::now();
        if (now - last_registry > std::chrono::milliseconds(500) || done == total) {
            last_registry = now;
            const auto& counts = sampler.window_samples();
            const uint64_t spp_done =
                counts.empty() ? (area_pixels ? done / area_pixels : 0)
                               : *std::min_element(counts.begin(), counts.end());
            live.spp_done.store(spp_done);
            entry.spp_done = spp_done;
            entry.samples_per_second = rate;
            entry.eta_seconds = live.eta.load();
            entry.elapsed_seconds = el;
            write_entry(entry);
        }
    };
    hooks.on_merged = [&](const Film& f, const IntRect& window) {
        tev_send(f, window);
        if (!o.checkpoint.empty() &&
            std::chrono::steady_clock::now() - last_checkpoint >
                std::chrono::duration<double>(o.checkpoint_every)) {
            write_checkpoint(f, o.checkpoint);
            last_checkpoint = std::chrono::steady_clock::now();
        }
    };
    const std::string default_png =
        o.png.empty() ? replace_extension(output, ".png") : o.png;
    hooks.on_write = [&](const Film& f, TaskType type, const std::string& payload) {
        const auto [token, path] = untoken(payload);
        try {
            switch (type) {
                case TaskType::kWriteSnapshot: {
                    const std::string out = path.empty() ? output : path;
                    write_outputs(f, seconds(), out, path.empty() ? o.png : "");
                    if (!o.quiet) std::cerr << ("\ntessera: wrote " + out + "\n");
                    control.reply(token, true, "wrote " + out);
                    break;
                }
                case TaskType::kWritePreview: {
                    const std::string png = path.empty() ? default_png : path;
                    write_outputs(f, seconds(), output, png);
                    if (!o.quiet)
                        std::cerr << ("\ntessera: wrote " + output + " and " + png + "\n");
                    control.reply(token, true, "wrote " + output + " and " + png);
                    break;
                }
                case TaskType::kTevConnect:
                    tev_connect(f, path);
                    tev_send(f, f.region());  // a (re)connect repaints the whole image
                    control.reply(token, true, "connecting to tev at " + tev_endpoint.str());
                    break;
                case TaskType::kWriteExit: {
                    if (signals.signal() == 0) stop_by_user.store(true);
                    // A partial stands for its whole sample range (tessera merge trusts it), so
                    // a stopped --sample-range render leaves only its checkpoint behind.
                    if (!partial) write_final(seconds());
                    write_checkpoint(f, checkpoint_on_stop);
                    const std::string wrote =
                        partial ? (checkpoint_on_stop.empty() ? std::string("nothing")
                                                              : "checkpoint " + checkpoint_on_stop)
                                : output + (checkpoint_on_stop.empty()
                                                ? ""
                                                : " and checkpoint " + checkpoint_on_stop);
                    if (!o.quiet)
                        std::cerr << ("\ntessera: stopped; wrote " + wrote +
                                      (checkpoint_on_stop.empty()
                                           ? std::string()
                                           : " (continue with: tessera render --resume " +
                                                 checkpoint_on_stop + ")") +
                                      "\n");
                    control.reply(token, true, "stopped; wrote " + wrote);
                    break;
                }
                default:
                    break;
            }
        } catch (const std::exception& e) {
            // A failed write (bad path from ctl) must not end the render.
            std::cerr << ("tessera: warning: " + std::string(e.what()) + "\n");
            control.reply(token, false, e.what());
        }
    };
    if (o.tev) sampler.request(TaskType::kTevConnect, *o.tev);

    // Reads keys only when stdin is a TTY; its destructor (or a crash handler) restores the mode.
    auto keys = std::make_unique<TerminalKeys>([&](char c) {
            switch (c) {
                case 's': sampler.request(TaskType::kWriteSnapshot); break;
                case 'p': sampler.request(TaskType::kWritePreview); break;
                case 't': sampler.request(TaskType::kTevConnect); break;
                case 'q': sampler.request(TaskType::kWriteExit); break;
                case 'h':
                    std::cerr << "\nkeys: s save  p preview (EXR + PNG)  t connect tev  "
                                 "q write and quit  h help\n";
                    break;
                default: break;
            }
        });
    SamplerStats stats = sampler.run(source, splatter, film, so, hooks);
    keys.reset();  // terminal mode back before the summary is printed
    progress.finish();
    if (!stats.stopped_early) {
        write_final(stats.wall_seconds);
        if (!o.checkpoint.empty()) write_checkpoint(film, o.checkpoint);
    }
    if (tev) {
        tev_send(film, film.region());
        tev->flush(5.0);
    }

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
        if (stats.adaptive)
            std::cerr << summary_line(stats.adaptive_mean_spp, stats.adaptive_stopped_early,
                                      sample_end - sample_begin)
                      << "\n";
        if (!(partial && stats.stopped_early) && rescued.empty())
            std::cerr << "wrote " << output << (o.png.empty() ? "" : " and " + o.png) << "\n";
    }
    // 3: rendered, but the image is not where it was asked for (the message said where it is).
    if (!rescued.empty()) return 3;
    if (stop_by_user.load()) return 0;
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

}  // namespace tessera
