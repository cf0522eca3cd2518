// Replays the fuzz seed corpora and every committed regression input (tests/fuzz/corpus/<name>/,
// tests/fuzz/regressions/<name>/) through the harness bodies in the normal build.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <unistd.h>

#include "../fuzz/fuzz_harnesses.h"
#include "app/checkpoint_io.h"
#include "film/partial_file.h"
#include "materials/textures.h"

namespace tessera::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path kFuzzDir = fs::path(TESSERA_SOURCE_DIR) / "tests" / "fuzz";

std::vector<fs::path> inputs(const std::string& kind, const std::string& harness) {
    std::vector<fs::path> files;
    const fs::path dir = kFuzzDir / kind / harness;
    if (fs::is_directory(dir)) {
        for (const auto& e : fs::directory_iterator(dir))
            if (e.is_regular_file()) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

/// Runs every input of `kind` through `harness`; a failing input aborts the test process with
/// its path (see fail()). Returns how many ran.
size_t replay(const std::string& kind, const std::string& harness) {
    const auto& all = harnesses();
    const auto h = std::find_if(all.begin(), all.end(),
                                [&](const Harness& x) { return x.name == harness; });
    if (h == all.end()) return 0;
    size_t n = 0;
    for (const fs::path& p : inputs(kind, harness)) {
        std::ifstream in(p, std::ios::binary);
        const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
        current_input() = p.string();
        h->run(bytes.data(), bytes.size());
        ++n;
    }
    current_input().clear();
    return n;
}

class FuzzReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzReplay, SeedCorpusRunsCleanly) {
    EXPECT_GT(replay("corpus", GetParam()), 0u) << "no seed corpus for " << GetParam();
}

TEST_P(FuzzReplay, RegressionInputsRunCleanly) {
    // Harnesses without findings have no regression directory; those with one must replay it.
    const size_t n = replay("regressions", GetParam());
    EXPECT_EQ(n, inputs("regressions", GetParam()).size());
}

INSTANTIATE_TEST_SUITE_P(Harnesses, FuzzReplay,
                         ::testing::Values("scene", "ply", "partial", "control", "tev", "image",
                                           "checkpoint"),
                         [](const auto& info) { return info.param; });

// The findings' messages (the replay above only shows that nothing crashes).

std::string read_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(FuzzFindings, PartialRegionLargerThanTheFileIsRefusedBeforeAllocating) {
    // Regression input: 2^20 × 2^20 region, 22 channels, a few hundred bytes of file (the
    // harness's first byte 1 = checksum appended).
    std::string b = read_bytes(kFuzzDir / "regressions/partial/huge-region-before-sums").substr(1);
    uint64_t h = 14695981039346656037ull;
    for (unsigned char c : b) h = (h ^ c) * 1099511628211ull;
    for (int i = 0; i < 8; ++i) b.push_back(char(uint8_t(h >> (8 * i))));
    const fs::path p = fs::temp_directory_path() / ("fuzz_partial_" + std::to_string(getpid()));
    std::ofstream(p, std::ios::binary) << b;
    try {
        read_partial(p.string());
        ADD_FAILURE() << "read_partial accepted a 2^20 x 2^20 region";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("region 1048576x1048576 x 22 channels needs"),
                  std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
    fs::remove(p);
}

/// read_checkpoint's FlagError message for a checkpoint whose extra blob is `extra`.
std::string checkpoint_error(const std::string& extra) {
    const fs::path p = fs::temp_directory_path() / ("fuzz_ck_" + std::to_string(getpid()));
    PartialInfo info;
    info.extra = extra;
    write_partial(p.string(), Film(FilmLayout::from_preset("s8v"), 2, 2, {0, 0, 2, 2}), info);
    std::string what;
    try {
        read_checkpoint(p.string());
    } catch (const FlagError& e) {
        what = e.what();
    }
    fs::remove(p);
    return what;
}

TEST(FuzzFindings, CheckpointWithMalformedNumbersIsAFlagErrorNamingThem) {
    EXPECT_NE(checkpoint_error("tessera-checkpoint 1\nwindows=1,x2\n")
                  .find(": malformed window count \"x2\""),
              std::string::npos);
    EXPECT_NE(checkpoint_error("tessera-checkpoint 1\nopt.tile-size=big\n")
                  .find(": malformed option tile-size=big"),
              std::string::npos);
    EXPECT_EQ(checkpoint_error("tessera-checkpoint 1\nopt.tile-size=16\nwindows=1,2\n"), "");
}

TEST(FuzzFindings, ImageWithANanTexelIsRefusedNamingIt) {
    // Regression input: a PFM holding NaN (first byte: the harness's extension choice).
    const std::string b = read_bytes(kFuzzDir / "regressions/image/pfm-with-nan").substr(1);
    const fs::path p = fs::temp_directory_path() / ("fuzz_nan_" + std::to_string(getpid()) + ".pfm");
    std::ofstream(p, std::ios::binary) << b;
    try {
        read_rgb_image(p.string(), *ColorEncoding::parse("linear"));
        ADD_FAILURE() << "read_rgb_image accepted a NaN texel";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(" is NaN; a texture needs finite values"),
                  std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("texel ("), std::string::npos) << e.what();
    }
    fs::remove(p);
}

TEST(FuzzHarness, FailureAbortsNamingTheInput) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    current_input() = "some/input";
    EXPECT_DEATH(fail("broken invariant"), "fuzz harness failure: broken invariant\n  input: some/input");
    current_input().clear();
}

TEST(FuzzHarness, EveryHarnessIsListed) {
    EXPECT_EQ(harnesses().size(), 7u);
}

}  // namespace
}  // namespace tessera::fuzz
