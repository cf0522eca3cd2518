// Replays the fuzz seed corpora and every committed regression input (tests/fuzz/corpus/<name>/,
// tests/fuzz/regressions/<name>/) through the harness bodies in the normal build.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "../fuzz/fuzz_harnesses.h"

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
                         ::testing::Values("scene", "ply", "partial", "control", "tev", "image"),
                         [](const auto& info) { return info.param; });

TEST(FuzzHarness, FailureAbortsNamingTheInput) {
    current_input() = "some/input";
    EXPECT_DEATH(fail("broken invariant"), "fuzz harness failure: broken invariant\n  input: some/input");
    current_input().clear();
}

TEST(FuzzHarness, EveryHarnessIsListed) {
    EXPECT_EQ(harnesses().size(), 6u);
}

}  // namespace
}  // namespace tessera::fuzz
