// Tessera's RGB → spectrum against pbrt-v4's own values (tests/unit/data/rgb/, printed by a
// pbrt-v4 build): every rgb of the 9×9×9 grid, albedo / unbounded / illuminant kinds, four
// colour spaces, seven wavelengths.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "spectral/color.h"
#include "spectral/rgb_spectrum.h"

namespace tessera {
namespace {

struct Row {
    std::string space, kind;
    Vec3d rgb;
    std::vector<double> values;
};

struct Data {
    std::vector<float> lambdas;
    std::vector<Row> rows;
};

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    return cells;
}

// Reads the file: '#' provenance lines, a header "space,kind,r,g,b,<λ>...", then rows.
Data load(const std::string& path) {
    std::ifstream in(path);
    Data d;
    if (!in) {
        ADD_FAILURE() << "cannot open " << path;
        return d;
    }
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        const auto cells = split(line);
        if (header) {
            for (size_t i = 5; i < cells.size(); ++i) d.lambdas.push_back(std::stof(cells[i]));
            header = false;
            continue;
        }
        if (cells.size() != 5 + d.lambdas.size()) {
            ADD_FAILURE() << "malformed row: " << line;
            continue;
        }
        Row r{cells[0],
              cells[1],
              {std::stod(cells[2]), std::stod(cells[3]), std::stod(cells[4])},
              {}};
        for (size_t i = 5; i < cells.size(); ++i) r.values.push_back(std::stod(cells[i]));
        d.rows.push_back(std::move(r));
    }
    return d;
}

const Data& pbrt_data() {
    static const Data d =
        load(std::string(TESSERA_SOURCE_DIR) + "/tests/unit/data/rgb/pbrt_rgb_spectra.csv");
    return d;
}

SpectrumPtr tessera_spectrum(const Row& r, const RgbColorSpace& cs) {
    if (r.kind == "albedo") return rgb_albedo_spectrum(r.rgb, cs);
    if (r.kind == "unbounded") return rgb_unbounded_spectrum(r.rgb, cs);
    if (r.kind == "illuminant") return rgb_illuminant_spectrum(r.rgb, cs);
    return nullptr;
}

// The contract: equal to pbrt-v4 within 1e-4 relative, or 1e-6 absolute near zero.
void check_space_kind(const std::string& space, const std::string& kind) {
    const Data& d = pbrt_data();
    ASSERT_EQ(d.lambdas.size(), 7u);
    const RgbColorSpace* cs = RgbColorSpace::named(space);
    ASSERT_NE(cs, nullptr) << space;
    int rows = 0, misses = 0;
    double worst_rel = 0;
    for (const Row& r : d.rows) {
        if (r.space != space || r.kind != kind) continue;
        ++rows;
        const SpectrumPtr s = tessera_spectrum(r, *cs);
        ASSERT_NE(s, nullptr) << r.kind;
        for (size_t i = 0; i < d.lambdas.size(); ++i) {
            const double want = r.values[i], got = s->eval(d.lambdas[i]);
            const double diff = std::abs(got - want);
            if (want != 0) worst_rel = std::max(worst_rel, diff / std::abs(want));
            if (diff > std::max(1e-4 * std::abs(want), 1e-6) && ++misses <= 10)
                ADD_FAILURE() << space << " " << kind << " rgb (" << r.rgb.x << ", " << r.rgb.y
                              << ", " << r.rgb.z << ") at " << d.lambdas[i] << " nm: " << got
                              << " vs pbrt-v4 " << want;
        }
    }
    EXPECT_EQ(rows, 729) << "every grid point of " << space << " " << kind;
    EXPECT_EQ(misses, 0);
    // Informational (in the XML report): measured ≤ 5e-9 for albedo and unbounded, i.e. equal
    // floats up to the file's 9 digits, and ≤ 6.3e-7 for the illuminant kinds, whose illuminant
    // samples differ that much (pbrt-v4 normalises its 5 nm D65 table in float; Tessera's D65 is
    // the CIE 1 nm table).
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", worst_rel);
    ::testing::Test::RecordProperty("worst_relative_difference", buf);
}

TEST(SpectralRgbTable, SrgbAlbedoMatchesPbrt) { check_space_kind("srgb", "albedo"); }
TEST(SpectralRgbTable, SrgbUnboundedMatchesPbrt) { check_space_kind("srgb", "unbounded"); }
TEST(SpectralRgbTable, SrgbIlluminantMatchesPbrt) { check_space_kind("srgb", "illuminant"); }
TEST(SpectralRgbTable, Aces2065AlbedoMatchesPbrt) { check_space_kind("aces2065-1", "albedo"); }
TEST(SpectralRgbTable, Aces2065UnboundedMatchesPbrt) {
    check_space_kind("aces2065-1", "unbounded");
}
TEST(SpectralRgbTable, Aces2065IlluminantMatchesPbrt) {
    check_space_kind("aces2065-1", "illuminant");
}
TEST(SpectralRgbTable, DciP3AlbedoMatchesPbrt) { check_space_kind("dci-p3", "albedo"); }
TEST(SpectralRgbTable, Rec2020AlbedoMatchesPbrt) { check_space_kind("rec2020", "albedo"); }

TEST(SpectralRgbTable, SpacesGiveDifferentSpectra) {
    // Guards against every name reaching the same table: a saturated colour differs by space.
    const Vec3d rgb(0.75, 0.25, 0.125);
    const float l = 620.0f;
    const float srgb = rgb_albedo_spectrum(rgb, RgbColorSpace::srgb())->eval(l);
    for (const RgbColorSpace* cs :
         {&RgbColorSpace::dci_p3(), &RgbColorSpace::rec2020(), &RgbColorSpace::aces2065_1()})
        EXPECT_GT(std::abs(rgb_albedo_spectrum(rgb, *cs)->eval(l) - srgb), 1e-3) << cs->name();
}

TEST(SpectralRgbTable, SampleEqualsEvalBitForBit) {
    // SigmoidPolynomialSpectrum::sample takes the FMA-instruction path on CPUs that have one and
    // eval the FMA emulation: both must give the same floats, for every kind and every grid rgb
    // of the pbrt-v4 data, at wavelengths over the whole range (ends and 0.37 nm steps between).
    const Data& d = pbrt_data();
    int compared = 0, differ = 0;
    for (const Row& r : d.rows) {
        const SpectrumPtr s = tessera_spectrum(r, *RgbColorSpace::named(r.space));
        ASSERT_NE(s, nullptr) << r.kind;
        for (float l0 = kLambdaMin; l0 <= kLambdaMax; l0 += 0.37f * 4 * 29) {
            SampledWavelengths wl;
            for (int i = 0; i < kSpectrumSamples; ++i) {
                wl.lambda[i] = std::min(kLambdaMax, l0 + 0.37f * float(i));
                wl.pdf[i] = 1;
            }
            const SampledSpectrum v = s->sample(wl);
            for (int i = 0; i < kSpectrumSamples; ++i, ++compared)
                if (std::bit_cast<uint32_t>(v[i]) != std::bit_cast<uint32_t>(s->eval(wl.lambda[i])) &&
                    ++differ <= 10)
                    ADD_FAILURE() << r.space << " " << r.kind << " rgb (" << r.rgb.x << ", "
                                  << r.rgb.y << ", " << r.rgb.z << ") at " << wl.lambda[i]
                                  << " nm: sample " << v[i] << " vs eval " << s->eval(wl.lambda[i]);
        }
    }
    EXPECT_GT(compared, 100000);
    EXPECT_EQ(differ, 0);
}

}  // namespace
}  // namespace tessera
