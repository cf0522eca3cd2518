// merge_partial_paths / assemble_region_paths (tessera merge): the header-first checks and the
// row-major pass that reads every file once and adds it while in the cache must give exactly
// the sums of the in-memory merge (merge_partial_files: AccumBuffer::merge_into, one fixed_add
// per value) whatever the reader threads (saturations included, with one); corruption names the
// file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "app/partial_merge.h"
#include "core/fixed_point.h"
#include "film/partial_file.h"
#include "partial_test_util.h"

namespace tessera {
namespace {

std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("tessera_merge_" + name)).string();
}

/// A film of random sums; `huge` puts some near ±2^63 so that adding them saturates.
Film random_film(uint32_t seed, const IntRect& region, bool huge) {
    Film f(FilmLayout::aov(), 37, 23, region);
    std::mt19937_64 rng(seed);
    for (int64_t& v : f.accum().data()) {
        v = int64_t(rng() >> 20) - (int64_t(1) << 43);
        if (huge && rng() % 7 == 0) {  // within 1000 of either end of the range, inside it
            const int64_t d = int64_t(rng() % 1000);
            v = rng() % 2 ? kFixedMax - d : kFixedMin + d;
        }
    }
    f.accum().add_overflows(seed % 3);
    return f;
}

TEST(PartialMerge, PathMergeEqualsTheInMemoryMergeSaturationsIncluded) {
    for (bool huge : {false, true}) {
        std::vector<PartialFile> parts;
        std::vector<std::string> paths;
        for (int k = 0; k < 7; ++k) {
            const PartialInfo info = info_for(uint64_t(k) * 2, uint64_t(k) * 2 + 2);
            parts.push_back(PartialFile{info, random_film(uint32_t(k + 10 * huge), {0, 0, 37, 23}, huge)});
            paths.push_back(temp_path("range" + std::to_string(k) + ".tspart"));
            write_partial(paths.back(), parts.back().film, info);
        }
        const PartialFile want = merge_partial_files(parts);
        if (huge) {
            EXPECT_GT(want.film.accum().overflows(), 7u);  // the saturating path is exercised
        }
        // Saturating adds do not commute: with saturations (counted; that image is wrong anyway)
        // only one reader thread, which adds in the files' order as merge_partial_files does,
        // is exact; without them every thread count is.
        for (int jobs : {1, 2, 3, 7}) {
            if (huge && jobs > 1) continue;
            PartialMergeOptions o;
            o.jobs = jobs;
            o.spp = 14;
            const PartialFile got = merge_partial_paths(paths, o);
            EXPECT_EQ(got.film.accum().data(), want.film.accum().data()) << jobs << " jobs";
            EXPECT_EQ(got.film.accum().overflows(), want.film.accum().overflows()) << jobs;
            EXPECT_EQ(got.info.spp, 14u);
            EXPECT_EQ(got.film.metadata().at("sample_ranges"), want.film.metadata().at("sample_ranges"));
        }
        for (const auto& p : paths) std::filesystem::remove(p);
    }
}

TEST(PartialMerge, RegionAssemblyPlacesEveryRegion) {
    const std::vector<IntRect> regions = {{0, 0, 37, 5}, {0, 5, 20, 23}, {20, 5, 37, 23}};
    std::vector<std::string> paths;
    Film whole(FilmLayout::aov(), 37, 23, {0, 0, 37, 23});
    for (size_t k = 0; k < regions.size(); ++k) {
        const Film f = random_film(uint32_t(k), regions[k], false);
        f.accum().merge_into(whole.accum());
        paths.push_back(temp_path("region" + std::to_string(k) + ".tspart"));
        write_partial(paths.back(), f, info_for(0, 4));
    }
    for (int jobs : {1, 2, 3}) {
        const PartialFile got = assemble_region_paths(paths, jobs);
        EXPECT_EQ(got.film.region(), (IntRect{0, 0, 37, 23}));
        EXPECT_EQ(got.film.accum().data(), whole.accum().data()) << jobs << " jobs";
        EXPECT_EQ(got.film.accum().overflows(), whole.accum().overflows());
    }
    for (const auto& p : paths) std::filesystem::remove(p);
}

TEST(PartialMerge, ACorruptOrMismatchedFileIsNamedBeforeOrWhileItIsAdded) {
    std::vector<std::string> paths;
    for (int k = 0; k < 4; ++k) {
        paths.push_back(temp_path("c" + std::to_string(k) + ".tspart"));
        write_partial(paths.back(), random_film(uint32_t(k), {0, 0, 37, 23}, false),
                      info_for(uint64_t(k), uint64_t(k) + 1));
    }
    auto error_of = [&](int jobs) {
        try {
            PartialMergeOptions o;
            o.jobs = jobs;
            merge_partial_paths(paths, o);
        } catch (const std::runtime_error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(error_of(2), "no error");
    // A flipped byte in the middle of the sums of the third file: its checksum, named.
    {
        std::fstream f(paths[2], std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(long(std::filesystem::file_size(paths[2]) / 2));
        f.put('\x5a');
    }
    for (int jobs : {1, 2}) {
        const std::string m = error_of(jobs);
        EXPECT_NE(m.find(paths[2]), std::string::npos) << m;
        EXPECT_NE(m.find("checksum"), std::string::npos) << m;
    }
    // Another seed: refused from the headers, naming both files.
    write_partial(paths[2], random_film(2, {0, 0, 37, 23}, false), [] {
        PartialInfo i = info_for(2, 3);
        i.seed = 7;
        return i;
    }());
    const std::string m = error_of(1);
    EXPECT_NE(m.find(paths[2] + " is another picture than " + paths[0]), std::string::npos) << m;
    EXPECT_NE(m.find("seed"), std::string::npos) << m;
    for (const auto& p : paths) std::filesystem::remove(p);
}

}  // namespace
}  // namespace tessera
