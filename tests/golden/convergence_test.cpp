// Convergence of the Cornell box: RMSE against the 4096-spp reference for spp 4…256 must fall
// as N^(−1/2), i.e. the least-squares log-log slope lies in [−0.55, −0.45].
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "app/image_compare.h"
#include "golden_util.h"

using namespace tessera;
using namespace tessera::testing;

namespace {

std::string record_value(const std::string& path, const std::string& key) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    std::smatch m;
    if (!std::regex_search(text, m, std::regex("\"" + key + "\"\\s*:\\s*\"?([^\",\\n]+)")))
        throw std::runtime_error(path + ": no " + key);
    return m[1];
}

double img_pixels(const ImageData& im) { return double(im.width) * im.height; }

}  // namespace

TEST(Convergence, CornellRmseSlopeIsMinusOneHalf) {
    const std::string dir = source_path("references/scenes/cornell-box");
    const std::string rec = dir + "/reference.json";
    const ImageData ref = read_image(dir + "/reference.exr");
    const ImageData var = read_image(dir + "/reference_variance.exr");
    const double ref_spp = std::stod(record_value(rec, "reference_spp"));
    const int c_ref = ref.channel_index("Y"), c_var = var.channel_index("Y");
    ASSERT_GE(c_ref, 0);
    ASSERT_GE(c_var, 0);
    // The reference's own noise adds mean(σ²)/N_ref to every MSE; remove it so the slope is
    // that of the test renders alone (at 256 spp it would otherwise flatten the fit by ~3 %).
    double mean_var = 0;
    for (int y = 0; y < var.height; ++y)
        for (int x = 0; x < var.width; ++x) mean_var += var.value(var.x0 + x, var.y0 + y, c_var);
    mean_var /= double(var.width) * var.height;

    std::vector<double> lx, ly;
    // MSE averaged over independent seeds: rare bright paths make one seed's MSE noisy.
    constexpr int kSeeds = 4;
    for (uint64_t spp = 4; spp <= 256; spp *= 2) {
        double mse = 0;
        for (int seed = 0; seed < kSeeds; ++seed) {
            RenderCommandOptions o;
            o.scene = dir + "/cornell-box.pbrt";
            o.resolution = record_value(rec, "ci_resolution");
            o.spectrum = record_value(rec, "ci_spectrum");
            o.filter = record_value(rec, "ci_filter");
            o.spp = spp;
            o.seed = 77 + uint64_t(seed);  // independent of the reference's seed
            o.threads = 2;
            const RenderRun r = render(o);
            const ImageData img = image_from_film(*r.film);
            const int c = img.channel_index("Y");
            for (int y = 0; y < img.height; ++y)
                for (int x = 0; x < img.width; ++x) {
                    const double d = img.value(img.x0 + x, img.y0 + y, c) -
                                     ref.value(ref.x0 + x, ref.y0 + y, c_ref);
                    mse += d * d;
                }
        }
        mse = mse / (double(kSeeds) * img_pixels(ref)) - mean_var / ref_spp;
        ASSERT_GT(mse, 0) << spp << " spp";
        std::cout << spp << " spp: RMSE(Y) " << std::sqrt(mse) << "\n";
        lx.push_back(std::log(double(spp)));
        ly.push_back(0.5 * std::log(mse));
    }
    const double n = double(lx.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < lx.size(); ++i) {
        sx += lx[i];
        sy += ly[i];
        sxx += lx[i] * lx[i];
        sxy += lx[i] * ly[i];
    }
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    std::cout << "log-log slope " << slope << "\n";
    EXPECT_GE(slope, -0.55);
    EXPECT_LE(slope, -0.45);
}
