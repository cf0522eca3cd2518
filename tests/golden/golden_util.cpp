// In-process rendering for tests, through the same job resolution as `tessera render`.
#include "golden_util.h"

#include <gtest/gtest.h>

#include "film/exr_io.h"

#include <sys/wait.h>

#include <cstdio>

namespace tessera::testing {

std::string source_path(const std::string& relative) {
    return std::string(TESSERA_SOURCE_DIR) + "/" + relative;
}

RenderRun render(const RenderCommandOptions& o) {
    RenderRun r;
    r.job = make_render_job(o);
    RenderJob& j = *r.job;
    r.film = std::make_unique<Film>(j.layout, j.width, j.height, j.region);
    ImageSampler sampler;
    r.stats = sampler.run(*j.source, *j.splatter, *r.film, sampler_options(o, j));
    return r;
}

int run_command(const std::string& cmd, std::string* output) {
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return -1;
    char buf[4096];
    std::string out;
    while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    const int st = pclose(p);
    if (output) *output = out;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

double channel_mean(const Film& film, int c) {
    const IntRect& r = film.region();
    std::vector<double> v(size_t(film.layout().value_channels()));
    double sum = 0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            film.pixel_values(x, y, v.data());
            sum += v[size_t(c)];
        }
    return sum / (double(r.width()) * r.height());
}

RenderCommandOptions with_sampler(RenderCommandOptions base, const SamplerConfig& c) {
    base.threads = c.threads;
    base.tile_size = c.tile;
    base.tile_multiplier = c.mult;
    base.sampler = c.sampler;
    return base;
}

RenderRun expect_one_film(const RenderCommandOptions& base, const SamplerConfig& reference,
                          const std::vector<SamplerConfig>& configs) {
    RenderRun ref = render(with_sampler(base, reference));
    const std::string ref_hash = film_hash_hex(*ref.film);
    for (const SamplerConfig& c : configs) {
        const RenderRun r = render(with_sampler(base, c));
        EXPECT_EQ(r.film->accum().data(), ref.film->accum().data())
            << c.threads << " threads, tile " << c.tile << ", multiplier " << c.mult << ", "
            << c.sampler;
        EXPECT_EQ(film_hash_hex(*r.film), ref_hash);
    }
    return ref;
}

void expect_region_matches(const Film& part, const Film& full) {
    const IntRect& r = part.region();
    const int ch = part.layout().channels();
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x)
            for (int c = 0; c < ch; ++c)
                ASSERT_EQ(part.accum().pixel(x, y)[c], full.accum().pixel(x, y)[c])
                    << "pixel " << x << "," << y << " channel " << c;
}

}  // namespace tessera::testing
