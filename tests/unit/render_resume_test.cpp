// Resumed renders: a batch schedule continuing per-window counts, and a tiled render stopped at
// any merge and resumed from its per-window sample counts giving the uninterrupted film bit
// for bit.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/rng.h"
#include "film/film.h"
#include "film/filter.h"
#include "film/splatter.h"
#include "render/batch_schedule.h"
#include "render/image_sampler.h"

namespace tessera {
namespace {

constexpr int kW = 23;
constexpr int kH = 17;

class NoiseSource : public SampleSource {
  public:
    void evaluate(int x, int y, uint64_t s, FilmSample& out) const override {
        const SampleStream rs(11, uint32_t(x), uint32_t(y), s);
        out.px = float(x) + rs.get(0u);
        out.py = float(y) + rs.get(1u);
        for (int i = 0; i < kSpectrumSamples; ++i) {
            out.wl.lambda[i] = 380.0f + 320.0f * rs.get(uint32_t(2 + i));
            out.wl.pdf[i] = 1.0f / 320.0f;
            out.L[i] = 2.0f * rs.get(uint32_t(6 + i));
        }
        out.aov = {rs.get(10u), rs.get(11u), rs.get(12u)};
    }
};

struct Rig {
    FilmLayout layout;
    std::unique_ptr<Filter> filter = make_filter("gaussian");
    Splatter splatter{layout, *filter, IntRect{0, 0, kW, kH}};
    NoiseSource source;
    Film film() const { return Film(layout, kW, kH, IntRect{0, 0, kW, kH}); }
};

SamplerOptions tiled(int threads, uint64_t spp) {
    SamplerOptions o;
    o.threads = threads;
    o.tile_size = 5;
    o.sample_end = spp;
    return o;
}

TEST(RenderResumeTest, ScheduleContinuesEachWindowFromItsOwnCount) {
    BatchSchedule sched(3, 4, false, {1, 4, 0});
    std::vector<uint64_t> got = {1, 4, 0};
    while (auto item = sched.next()) {
        ASSERT_NE(item->window, 1) << "window 1 already had the total";
        EXPECT_EQ(item->scheduled, got[size_t(item->window)]);
        got[size_t(item->window)] += item->batch;
    }
    EXPECT_EQ(got, (std::vector<uint64_t>{4, 4, 4}));
    EXPECT_EQ(sched.scheduled(0), 4u);
    EXPECT_EQ(sched.scheduled(2), 4u);
}

TEST(RenderResumeTest, ScheduleWithEveryWindowDoneIsFinished) {
    BatchSchedule sched(2, 3, false, {3, 5});
    EXPECT_TRUE(sched.finished());
    EXPECT_FALSE(sched.next().has_value());
}

TEST(RenderResumeTest, ScheduleRejectsWrongStartSize) {
    EXPECT_THROW(BatchSchedule(3, 4, false, {1, 2}), std::invalid_argument);
}

TEST(RenderResumeTest, UninterruptedRunReportsTheTargetInEveryWindow) {
    Rig su;
    Film film = su.film();
    ImageSampler sampler;
    sampler.run(su.source, su.splatter, film, tiled(2, 6));
    ASSERT_FALSE(sampler.windows().empty());
    EXPECT_EQ(sampler.window_samples(), std::vector<uint64_t>(sampler.windows().size(), 6));
}

// Stops after `stop_after` merges (a kWriteExit from the merge thread, like a signal), then
// resumes into a copy of the stopped film from the reported counts.
void check_resume(int stop_after, int threads, uint64_t spp) {
    Rig su;
    Film whole = su.film();
    ImageSampler ref;
    ref.run(su.source, su.splatter, whole, tiled(threads, spp));

    Film part = su.film();
    ImageSampler first;
    int merges = 0;
    std::vector<uint64_t> at_exit;
    SamplerHooks hooks;
    hooks.on_merged = [&](const Film&, const IntRect&) {
        if (++merges == stop_after) first.request(TaskType::kWriteExit);
    };
    hooks.on_write = [&](const Film&, TaskType type, const std::string&) {
        if (type == TaskType::kWriteExit) at_exit = first.window_samples();
    };
    const SamplerStats st = first.run(su.source, su.splatter, part, tiled(threads, spp), hooks);
    ASSERT_TRUE(st.stopped_early);
    ASSERT_EQ(at_exit, first.window_samples());
    uint64_t min_count = spp;
    for (uint64_t c : at_exit) min_count = std::min(min_count, c);
    EXPECT_LT(min_count, spp) << "the stop came too late to test anything";
    EXPECT_NE(part.accum().data(), whole.accum().data());

    SamplerOptions resume = tiled(threads == 1 ? 3 : 1, spp);  // other thread count on purpose
    resume.window_start = at_exit;
    ImageSampler second;
    second.run(su.source, su.splatter, part, resume);
    EXPECT_EQ(part.accum().data(), whole.accum().data()) << "stopped after " << stop_after;
    EXPECT_EQ(second.window_samples(), std::vector<uint64_t>(at_exit.size(), spp));
}

TEST(RenderResumeTest, ResumeAfterFirstMergeIsBitIdentical) { check_resume(1, 2, 7); }
TEST(RenderResumeTest, ResumeMidRenderIsBitIdentical) { check_resume(9, 3, 7); }
TEST(RenderResumeTest, ResumeLateIsBitIdentical) { check_resume(40, 1, 7); }

TEST(RenderResumeTest, UnlimitedStopThenResumeToTargetIsBitIdentical) {
    Rig su;
    Film whole = su.film();
    ImageSampler ref;
    ref.run(su.source, su.splatter, whole, tiled(2, 5));

    Film part = su.film();
    ImageSampler first;
    int merges = 0;
    SamplerHooks hooks;
    hooks.on_merged = [&](const Film&, const IntRect&) {
        if (++merges == 30) first.request(TaskType::kPoison);
    };
    SamplerOptions unl = tiled(2, 1);
    unl.unlimited = true;
    first.run(su.source, su.splatter, part, unl, hooks);
    std::vector<uint64_t> counts = first.window_samples();
    for (uint64_t c : counts) ASSERT_LE(c, 5u) << "stopped later than the test assumes";

    SamplerOptions resume = tiled(2, 5);
    resume.window_start = counts;
    ImageSampler second;
    second.run(su.source, su.splatter, part, resume);
    EXPECT_EQ(part.accum().data(), whole.accum().data());
}

TEST(RenderResumeTest, WrongWindowCountIsRejected) {
    Rig su;
    Film film = su.film();
    SamplerOptions o = tiled(1, 2);
    o.window_start = {1, 2, 3};
    ImageSampler sampler;
    EXPECT_THROW(sampler.run(su.source, su.splatter, film, o), std::invalid_argument);
}

TEST(RenderResumeTest, StochasticSamplerRefusesWindowStart) {
    Rig su;
    Film film = su.film();
    SamplerOptions o = tiled(1, 2);
    o.kind = SamplerOptions::Kind::kStochastic;
    o.window_start = {1};
    ImageSampler sampler;
    EXPECT_THROW(sampler.run(su.source, su.splatter, film, o), std::invalid_argument);
}

}  // namespace
}  // namespace tessera
