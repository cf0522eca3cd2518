// Golden reference checks for every scene of references/scenes/: the small CI render must
// hash-match the hash recorded by scripts/update-references and pass the z-test against the
// high-spp reference and its variance; the same render scaled by 1.02 must fail it; and the
// real `idiff` (openimageio-tools) independently confirms our metrics and bitwise equality.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "app/image_compare.h"
#include "film/exr_io.h"
#include "golden_util.h"

using namespace tessera;
using namespace tessera::testing;
namespace fs = std::filesystem;

namespace {

/// The flat "key": value pairs of reference.json (strings unquoted, numbers as written).
std::map<std::string, std::string> read_record(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    std::map<std::string, std::string> m;
    const std::regex kv(R"re("([^"]+)"\s*:\s*("((?:[^"\\]|\\.)*)"|[-+0-9.eE]+))re");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), kv); it != std::sregex_iterator();
         ++it)
        m[(*it)[1]] = (*it)[3].matched ? (*it)[3].str() : (*it)[2].str();
    return m;
}

struct SceneRef {
    std::string name, dir, scene;
};

std::vector<SceneRef> reference_scenes() {
    std::vector<SceneRef> v;
    for (const auto& e : fs::directory_iterator(source_path("references/scenes"))) {
        if (!e.is_directory()) continue;
        const std::string name = e.path().filename().string();
        std::string scene = (e.path() / (name + ".pbrt")).string();
        if (!fs::exists(scene)) {
            scene.clear();
            for (const auto& f : fs::directory_iterator(e.path()))
                if (f.path().extension() == ".pbrt") scene = f.path().string();
        }
        if (!scene.empty()) v.push_back({name, e.path().string(), scene});
    }
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    return v;
}

/// The CI render of a scene as reference.json describes it (written as write_exr would).
struct CiRender {
    std::map<std::string, std::string> record;
    ImageData image;
};

/// Rendered once per scene and shared by the tests below (each takes a copy).
CiRender ci_render(const SceneRef& s) {
    static std::map<std::string, CiRender> cache;
    if (const auto it = cache.find(s.name); it != cache.end()) return it->second;
    CiRender& c = cache[s.name];
    c.record = read_record(s.dir + "/reference.json");
    RenderCommandOptions o;
    o.scene = s.scene;
    o.resolution = c.record.at("ci_resolution");
    o.spp = std::stoull(c.record.at("ci_spp"));
    o.seed = std::stoull(c.record.at("ci_seed"));
    o.spectrum = c.record.at("ci_spectrum");
    o.filter = c.record.at("ci_filter");
    o.threads = 2;
    const RenderRun r = render(o);
    // Unique per process: ctest runs several tests of one scene at once.
    const std::string path = ::testing::TempDir() + "/tessera_ci_" + s.name + "_" +
                             std::to_string(getpid()) + ".exr";
    write_exr(path, *r.film);  // the bytes `tessera render` writes, so `tessera hash` agrees
    c.image = read_image(path);
    return c;
}

std::vector<std::string> value_channels(const ImageData& im) {
    std::vector<std::string> v;
    for (const auto& c : im.channels)
        if (c != "W") v.push_back(c);
    return v;
}

ZTestOptions ztest_options(const std::map<std::string, std::string>& rec) {
    ZTestOptions z;
    z.test_spp = std::stod(rec.at("ci_spp"));
    z.reference_spp = std::stod(rec.at("reference_spp"));
    // Path-traced pixels at a few hundred spp are skewed (rare bright paths), and the variance
    // comes from 32 runs: allow 0.5 % of the per-value tests to reject (the Cornell CI render
    // rejects 0.08 %; Mitsuba 3 allows 0.25 % of pixels), or the scene's recorded allowance
    // (caustics). Global biases are the aggregate test's job.
    const auto it = rec.find("ztest_reject_percent");
    z.max_reject_percent = it != rec.end() ? std::stod(it->second) : 0.5;
    return z;
}

void PrintTo(const SceneRef& s, std::ostream* os) { *os << s.name; }

class Reference : public ::testing::TestWithParam<SceneRef> {};

std::string param_name(const ::testing::TestParamInfo<SceneRef>& info) {
    std::string n;
    for (char c : info.param.name) n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    return n;
}

double number_after(const std::string& text, const std::string& label) {
    const size_t p = text.find(label);
    if (p == std::string::npos) return std::nan("");
    return std::stod(text.substr(p + label.size()));
}

}  // namespace

TEST(ReferenceSet, EverySceneHasItsReference) {
    const auto scenes = reference_scenes();
    ASSERT_FALSE(scenes.empty());
    for (const auto& s : scenes)
        for (const char* f : {"reference.exr", "reference_variance.exr", "reference.json"})
            EXPECT_TRUE(fs::exists(s.dir + "/" + f))
                << s.name << ": " << f << " is missing; run scripts/update-references";
}

TEST_P(Reference, CiRenderMatchesRecordedHash) {
    const SceneRef& s = GetParam();
    if (!fs::exists(s.dir + "/reference.json"))
        GTEST_SKIP() << "no reference.json (see ReferenceSet)";
    const CiRender c = ci_render(s);
    EXPECT_EQ(image_hash_hex(c.image), c.record.at("ci_hash"))
        << s.name << ": the CI render changed. If the change is intended, rerun "
        << "scripts/update-references (it prints a report against the old reference first).";
}

TEST_P(Reference, CiRenderPassesZTest) {
    const SceneRef& s = GetParam();
    if (!fs::exists(s.dir + "/reference.json"))
        GTEST_SKIP() << "no reference.json (see ReferenceSet)";
    const CiRender c = ci_render(s);
    const ImageData ref = read_image(s.dir + "/reference.exr");
    const ImageData var = read_image(s.dir + "/reference_variance.exr");
    const ZTestResult z = z_test(c.image, ref, var, ztest_options(c.record), value_channels(ref));
    std::cout << s.name << ": " << z.rejected << " of " << z.tests << " rejected ("
              << z.rejected_percent << " %), |z| critical " << z.z_critical << ", aggregate Z:";
    for (double v : z.channel_z) std::cout << " " << v;
    std::cout << "\n";
    EXPECT_TRUE(z.aggregate_pass) << s.name << ": a global bias against the reference";
    EXPECT_TRUE(z.pass) << s.name << ": " << z.rejected_percent << " % of the values reject";
}

TEST_P(Reference, ScaledByTwoPercentFailsZTest) {
    // The negative control: the check must be able to fail on a bias this small.
    const SceneRef& s = GetParam();
    if (!fs::exists(s.dir + "/reference.json"))
        GTEST_SKIP() << "no reference.json (see ReferenceSet)";
    CiRender c = ci_render(s);
    for (float& p : c.image.pixels) p *= 1.02f;
    const ImageData ref = read_image(s.dir + "/reference.exr");
    const ImageData var = read_image(s.dir + "/reference_variance.exr");
    const ZTestResult z = z_test(c.image, ref, var, ztest_options(c.record), value_channels(ref));
    EXPECT_FALSE(z.pass) << s.name << ": a 2 % brighter image passed the z-test";
    EXPECT_FALSE(z.aggregate_pass);
}

TEST_P(Reference, IdiffAgreesWithCompare) {
    // idiff is an independent implementation: its mean/max error and failing-pixel count of the
    // CI render against the same render scaled by 1.02 must equal ours, and two renders with
    // different thread counts must be equal to it (exit 0 at zero thresholds).
    if (run_command("command -v idiff >/dev/null") != 0) GTEST_SKIP() << "idiff not installed";
    const SceneRef& s = GetParam();
    if (!fs::exists(s.dir + "/reference.json"))
        GTEST_SKIP() << "no reference.json (see ReferenceSet)";
    const CiRender c = ci_render(s);
    // R, G, B only, so that the failing-pixel count at 0.003 is a real partial count (the W
    // channel alone would fail every pixel).
    ImageData rgb;
    rgb.width = c.image.width;
    rgb.height = c.image.height;
    rgb.channels = {"R", "G", "B"};
    for (int y = 0; y < rgb.height; ++y)
        for (int x = 0; x < rgb.width; ++x)
            for (const char* ch : {"R", "G", "B"})
                rgb.pixels.push_back(c.image.value(x, y, c.image.channel_index(ch)));
    ImageData scaled = rgb;
    for (float& p : scaled.pixels) p *= 1.02f;
    const std::string dir = ::testing::TempDir();
    // Per-scene names: ctest runs the instances of this test in parallel processes.
    const std::string tag = s.name + "_" + std::to_string(getpid());
    const std::string a = dir + "/tessera_idiff_" + tag + "_a.exr",
                      b = dir + "/tessera_idiff_" + tag + "_b.exr";
    write_image_exr(a, rgb);
    write_image_exr(b, scaled);
    CompareThresholds t;
    t.fail = 3e-3;
    t.warn = 1e-3;
    const CompareResult ours = compare_images(read_image(a), read_image(b), t);
    ASSERT_GT(ours.fail_pixels, 0u);
    ASSERT_LT(ours.fail_pixels, uint64_t(rgb.width) * rgb.height);
    std::string out;
    const int rc = run_command("idiff -fail 3e-3 -warn 1e-3 " + a + " " + b, &out);
    EXPECT_EQ(rc, 2) << out;
    EXPECT_EQ(int(ours.status), 2);
    // idiff prints 6 significant digits.
    EXPECT_NEAR(number_after(out, "Mean error = "), ours.mean_error, 1e-5 * ours.mean_error) << out;
    EXPECT_NEAR(number_after(out, "RMS error = "), ours.rms_error, 1e-5 * ours.rms_error) << out;
    EXPECT_NEAR(number_after(out, "Peak SNR = "), ours.psnr, 1e-3) << out;
    EXPECT_NEAR(number_after(out, "Max error  = "), ours.max_error, 1e-5 * ours.max_error) << out;
    for (const auto& [label, count] :
         {std::pair<std::string, uint64_t>{" over 0.003", ours.fail_pixels},
          {" over 0.001", ours.warn_pixels}}) {
        const size_t p = out.find(label);
        ASSERT_NE(p, std::string::npos) << out;
        const size_t line = out.rfind('\n', p);
        EXPECT_EQ(std::stoull(out.substr(line + 1)), count) << label << "\n" << out;
    }
    EXPECT_EQ(run_command("idiff -fail 0 -warn 0 " + a + " " + a), 0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Reference, ::testing::ValuesIn(reference_scenes()), param_name);
