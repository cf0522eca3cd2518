// The traversal bound of a render (issue 13, `scripts/bench --vs-embree`): renders a scene the
// way `tessera render` does, records every ray the render asks Embree about (RayLog), replays
// those same rays through rtcIntersect1 / rtcOccluded1 alone on the same threads, and reports the
// render's samples/s as a share of the samples/s that traversal alone would allow.
//
//   tessera_vs_embree_bench SCENE [--spp N] [--log-spp M] [--resolution WxH] [--threads T]
//                           [--maxdepth D] [--repeat R] [--csv FILE]
//
// The render is timed with the log off (R repeats, the median), at --spp. The rays are recorded
// from a second render at --log-spp (default min(spp, 8): the log takes 32 bytes a ray), then
// replayed R times, each thread taking a contiguous share of the rays in the order they were
// cast; the bound is samples(log) / replay wall time, scaled to samples/s.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "app/render_job.h"
#include "film/film.h"
#include "geometry/embree_scene.h"
#include "render/image_sampler.h"

using namespace tessera;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

struct Rendered {
    double seconds = 0;
    uint64_t samples = 0;
};

/// Renders as `tessera render` does (the job stays in `job`: the replay needs its scene).
Rendered render_once(const RenderCommandOptions& o, std::unique_ptr<RenderJob>& job) {
    job = make_render_job(o);
    const RenderJob& j = *job;
    Film film(j.layout, j.width, j.height, j.region);
    ImageSampler sampler;
    const SamplerStats st = sampler.run(*j.source, *j.splatter, film, sampler_options(o, j));
    return {st.wall_seconds, st.samples};
}

[[noreturn]] void usage(const char* why) {
    std::fprintf(stderr,
                 "tessera_vs_embree_bench: %s\nusage: tessera_vs_embree_bench SCENE [--spp N] "
                 "[--log-spp M] [--resolution WxH] [--threads T] [--maxdepth D] [--repeat R] "
                 "[--csv FILE]\n",
                 why);
    std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
    RenderCommandOptions o;
    o.quiet = true;
    uint64_t log_spp = 0;
    int repeat = 3;
    std::string csv;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) usage(("missing value for " + a).c_str());
            return argv[++i];
        };
        if (a == "--spp") o.spp = std::stoull(value());
        else if (a == "--log-spp") log_spp = std::stoull(value());
        else if (a == "--resolution") o.resolution = value();
        else if (a == "--threads") o.threads = std::stoi(value());
        else if (a == "--maxdepth") o.max_depth = std::stoi(value());
        else if (a == "--repeat") repeat = std::max(1, std::stoi(value()));
        else if (a == "--csv") csv = value();
        else if (!a.empty() && a[0] == '-') usage(("unknown flag " + a).c_str());
        else if (o.scene.empty()) o.scene = a;
        else usage("more than one scene");
    }
    if (o.scene.empty()) usage("no scene");

    try {
        // 1. The render's own speed, log off.
        std::vector<double> render_rates;
        std::unique_ptr<RenderJob> job;
        for (int r = 0; r < repeat; ++r) {
            const Rendered rr = render_once(o, job);
            render_rates.push_back(double(rr.samples) / rr.seconds);
        }
        const int threads = job->threads;
        const uint64_t spp = job->sample_end - job->sample_begin;

        // 2. Its rays, from a render at log_spp (same scene, same seed: the first log_spp samples
        // of every pixel are those of the timed render).
        RenderCommandOptions lo = o;
        lo.spp = log_spp ? log_spp : std::min<uint64_t>(spp, 8);
        RayLog log;
        EmbreeScene::set_ray_log(&log);
        const Rendered logged = render_once(lo, job);
        EmbreeScene::set_ray_log(nullptr);
        const std::vector<RayLog::Entry> rays = log.take();
        uint64_t shadow = 0;
        for (const RayLog::Entry& e : rays) shadow += e.shadow;
        const uint64_t closest = rays.size() - shadow;

        // 3. The same rays through Embree alone, on as many threads, each a contiguous share.
        const EmbreeScene& embree = job->built.scene->accel();
        std::vector<double> replay_seconds;
        uint64_t hits = 0;
        for (int r = 0; r < repeat; ++r) {
            std::vector<uint64_t> thread_hits(size_t(threads), 0);
            const auto t0 = std::chrono::steady_clock::now();
            std::vector<std::thread> pool;
            for (int t = 0; t < threads; ++t)
                pool.emplace_back([&, t] {
                    const size_t b = rays.size() * size_t(t) / size_t(threads);
                    const size_t e = rays.size() * size_t(t + 1) / size_t(threads);
                    thread_hits[size_t(t)] = embree.trace_raw(rays.data() + b, e - b);
                });
            for (auto& th : pool) th.join();
            replay_seconds.push_back(seconds_since(t0));
            hits = 0;
            for (uint64_t h : thread_hits) hits += h;
        }
        const double replay = median(replay_seconds);
        const double render_rate = median(render_rates);
        const double bound = double(logged.samples) / replay;
        const double per_sample_closest = double(closest) / double(logged.samples);
        const double per_sample_shadow = double(shadow) / double(logged.samples);

        std::printf("scene %s, %d threads, %llu spp timed (median of %d), %llu spp logged\n",
                    o.scene.c_str(), threads, (unsigned long long)spp, repeat,
                    (unsigned long long)*lo.spp);
        std::printf("rays per sample: %.3f closest-hit + %.3f shadow (%llu rays, %.1f%% hit)\n",
                    per_sample_closest, per_sample_shadow, (unsigned long long)rays.size(),
                    100.0 * double(hits) / double(std::max<size_t>(rays.size(), 1)));
        std::printf("Embree alone: %.3f M rays/s (%.3f M rays/s per thread)\n",
                    double(rays.size()) / replay * 1e-6,
                    double(rays.size()) / replay * 1e-6 / threads);
        std::printf("render: %.3f M samples/s; traversal bound: %.3f M samples/s; share %.1f%%\n",
                    render_rate * 1e-6, bound * 1e-6, 100.0 * render_rate / bound);
        if (!csv.empty()) {
            std::ofstream f(csv);
            f << "scene,threads,spp,closest_per_sample,shadow_per_sample,embree_mrays_s,"
                 "render_msamples_s,bound_msamples_s,share\n"
              << o.scene << ',' << threads << ',' << spp << ',' << per_sample_closest << ','
              << per_sample_shadow << ',' << double(rays.size()) / replay * 1e-6 << ','
              << render_rate * 1e-6 << ',' << bound * 1e-6 << ',' << render_rate / bound << '\n';
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "tessera_vs_embree_bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
