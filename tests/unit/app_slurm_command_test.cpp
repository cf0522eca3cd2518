// The Slurm front-end's pure parts: splitting a render into units (sample ranges or row bands,
// weighted), the partial names and the merge groups.
#include "app/slurm_command.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace tessera {
namespace {

TEST(SlurmSplit, EqualRangesCoverEverySampleOnce) {
    const auto u = split_render(10, 0, 0, 8, 8, 3, false, {});
    ASSERT_EQ(u.size(), 3u);
    EXPECT_EQ(u[0].sample_begin, 0u);
    for (size_t k = 1; k < u.size(); ++k) EXPECT_EQ(u[k].sample_begin, u[k - 1].sample_end);
    EXPECT_EQ(u.back().sample_end, 10u);
    EXPECT_EQ(u[0].sample_end, 3u);  // round(10/3)
    EXPECT_EQ(u[1].sample_end, 7u);  // round(20/3)
    for (const auto& x : u) EXPECT_EQ(x.y1 - x.y0, 8);
}

TEST(SlurmSplit, WeightsAndAtLeastOneEach) {
    const auto u = split_render(100, 0, 0, 4, 4, 3, false, {1, 2, 1});
    EXPECT_EQ(u[0].sample_end, 25u);
    EXPECT_EQ(u[1].sample_end, 75u);
    // A tiny weight still gets one sample.
    const auto v = split_render(4, 0, 0, 4, 4, 4, false, {100, 0.001, 0.001, 0.001});
    for (const auto& x : v) EXPECT_EQ(x.sample_end - x.sample_begin, 1u);
}

TEST(SlurmSplit, RegionsAreRowBandsOfTheRegion) {
    const auto u = split_render(16, 2, 4, 30, 36, 4, true, {1, 2, 2, 1});
    ASSERT_EQ(u.size(), 4u);
    EXPECT_EQ(u[0].y0, 4);
    EXPECT_EQ(u[3].y1, 36);
    for (size_t k = 1; k < u.size(); ++k) EXPECT_EQ(u[k].y0, u[k - 1].y1);
    for (const auto& x : u) {
        EXPECT_EQ(x.x0, 2);
        EXPECT_EQ(x.x1, 30);
        EXPECT_EQ(x.sample_begin, 0u);
        EXPECT_EQ(x.sample_end, 16u);
    }
    EXPECT_EQ(u[1].y1 - u[1].y0, 11);  // 32 rows × 2/6, rounded at the cumulative cut
}

TEST(SlurmSplit, RefusesImpossibleSplits) {
    EXPECT_THROW(split_render(3, 0, 0, 4, 4, 4, false, {}), std::invalid_argument);
    EXPECT_THROW(split_render(8, 0, 0, 4, 2, 3, true, {}), std::invalid_argument);
    EXPECT_THROW(split_render(8, 0, 0, 4, 4, 2, false, {1}), std::invalid_argument);
    EXPECT_THROW(split_render(8, 0, 0, 4, 4, 2, false, {1, 0}), std::invalid_argument);
    EXPECT_THROW(split_render(8, 0, 0, 4, 4, 0, false, {}), std::invalid_argument);
}

TEST(SlurmSplit, NamesAndGroups) {
    SlurmUnit u{4, 8, 0, 5, 32, 16};
    EXPECT_EQ(slurm_unit_name(u, false), "samples-4-8.tspart");
    EXPECT_EQ(slurm_unit_name(u, true), "region-0-5-32-16.tspart");
    int covered = 0, prev = 0;
    for (int g = 0; g < 7; ++g) {
        const auto [a, b] = slurm_group_units(100, 7, g);
        EXPECT_EQ(a, prev);
        EXPECT_GE(b - a, 14);
        covered += b - a;
        prev = b;
    }
    EXPECT_EQ(covered, 100);
}

}  // namespace
}  // namespace tessera
