// Reconstruction filters: analytic values, integrals, support, symmetry, the lookup table's
// accuracy, tile borders and the splat footprint.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "film/filter.h"
#include "film/splatter.h"

namespace tessera {
namespace {

// Midpoint rule over [-r, r]; the filters are piecewise smooth, so 2·10⁶ cells give ~1e-9.
double integrate(const Filter& f) {
    const int n = 2000000;
    const double r = f.radius(), h = 2 * r / n;
    double s = 0;
    for (int i = 0; i < n; ++i) s += f.eval_1d(float(-r + (i + 0.5) * h));
    return s * h;
}

double gauss(double x, double sigma) {
    return std::exp(-x * x / (2 * sigma * sigma)) / (sigma * std::sqrt(2 * M_PI));
}

TEST(FilmFilter, BoxIntegralIsWidth) {
    EXPECT_NEAR(integrate(*make_filter("box")), 1.0, 1e-5);
    EXPECT_NEAR(integrate(*make_filter("box", 1.5f)), 3.0, 1e-5);
}

TEST(FilmFilter, TentIntegralIsRadiusSquared) {
    EXPECT_NEAR(integrate(*make_filter("tent")), 4.0, 1e-5);
    EXPECT_NEAR(integrate(*make_filter("triangle", 1.0f)), 1.0, 1e-5);
}

TEST(FilmFilter, GaussianIntegralMatchesErf) {
    // ∫_{-r}^{r} (g(x) − g(r)) dx = erf(r / (σ√2)) − 2r·g(r)
    for (float r : {1.5f, 2.5f}) {
        const double expect = std::erf(r / (0.5 * std::sqrt(2.0))) - 2 * r * gauss(r, 0.5);
        EXPECT_NEAR(integrate(*make_filter("gaussian", r, 0.5f)), expect, 1e-5) << r;
    }
    EXPECT_NEAR(integrate(*make_filter("gaussian")), 0.970709, 1e-5);
}

TEST(FilmFilter, MitchellIntegralIsHalfRadius) {
    // M integrates to 1 over |t| < 2; f1(x) = M(2x / r) so ∫ f1 = r / 2.
    EXPECT_NEAR(integrate(*make_filter("mitchell")), 1.0, 1e-5);
    EXPECT_NEAR(integrate(*make_filter("mitchell", 3.0f)), 1.5, 1e-5);
}

TEST(FilmFilter, AnalyticValues) {
    auto m = make_filter("mitchell");
    // B = C = 1/3: M(0) = 16/18, M(1) = 1/18, M(1.5) = −0.0347222 (negative lobe)
    EXPECT_NEAR(m->eval_1d(0.0f), 16.0 / 18.0, 1e-6);
    EXPECT_NEAR(m->eval_1d(1.0f), 1.0 / 18.0, 1e-6);
    EXPECT_NEAR(m->eval_1d(1.5f), -0.0347222, 1e-6);
    auto g = make_filter("gaussian");
    EXPECT_NEAR(g->eval_1d(0.0f), gauss(0, 0.5) - gauss(1.5, 0.5), 1e-6);
    EXPECT_NEAR(g->eval_1d(0.7f), gauss(0.7, 0.5) - gauss(1.5, 0.5), 1e-6);
    auto t = make_filter("tent");
    EXPECT_FLOAT_EQ(t->eval_1d(0.5f), 1.5f);
    EXPECT_FLOAT_EQ(make_filter("box")->eval_1d(0.49f), 1.0f);
    EXPECT_FLOAT_EQ(g->eval(0.2f, 0.3f), g->eval_1d(0.2f) * g->eval_1d(0.3f));
}

TEST(FilmFilter, DefaultsNamesAndErrors) {
    EXPECT_FLOAT_EQ(make_filter("box")->radius(), 0.5f);
    EXPECT_FLOAT_EQ(make_filter("tent")->radius(), 2.0f);
    EXPECT_FLOAT_EQ(make_filter("triangle")->radius(), 2.0f);
    EXPECT_FLOAT_EQ(make_filter("gaussian")->radius(), 1.5f);
    EXPECT_FLOAT_EQ(make_filter("mitchell")->radius(), 2.0f);
    EXPECT_FLOAT_EQ(make_filter("mitchell", 1.25f)->radius(), 1.25f);
    EXPECT_EQ(make_filter("triangle")->name(), "tent");
    EXPECT_THROW(make_filter("lanczos"), std::invalid_argument);
    EXPECT_THROW(make_filter("gaussian", 1.5f, 0.0f), std::invalid_argument);
}

TEST(FilmFilter, SupportEndsAtRadius) {
    for (const char* name : {"box", "tent", "gaussian", "mitchell"}) {
        auto f = make_filter(name);
        const FilterTable t(*f);
        const float r = f->radius();
        for (float x : {r, -r, r + 1e-3f, -r - 0.5f, 10.0f}) {
            EXPECT_EQ(f->eval_1d(x), 0.0f) << name << " " << x;
            EXPECT_EQ(t.eval_1d(x), 0.0f) << name << " " << x;
        }
        EXPECT_GT(f->eval_1d(0.0f), 0.0f) << name;
        EXPECT_GT(t.eval_1d(0.0f), 0.0f) << name;
    }
    const FilterTable box(*make_filter("box"));
    EXPECT_EQ(box.eval_1d(std::nextafter(0.5f, 0.0f)), 1.0f);
    EXPECT_EQ(box.splat_weight_1d(0.5f), 1.0f);   // +r belongs to the support (half-open)
    EXPECT_EQ(box.splat_weight_1d(-0.5f), 0.0f);  // −r does not
}

TEST(FilmFilter, Symmetric) {
    std::mt19937 rng(7);
    for (const char* name : {"box", "tent", "gaussian", "mitchell"}) {
        auto f = make_filter(name);
        const FilterTable t(*f);
        std::uniform_real_distribution<float> u(0, f->radius() * 1.2f);
        for (int i = 0; i < 1000; ++i) {
            const float x = u(rng);
            EXPECT_EQ(f->eval_1d(x), f->eval_1d(-x)) << name;
            EXPECT_EQ(t.eval_1d(x), t.eval_1d(-x)) << name;
        }
    }
}

TEST(FilmFilter, TableMatchesAnalytic) {
    std::mt19937 rng(11);
    for (const char* name : {"box", "tent", "gaussian", "mitchell"}) {
        auto f = make_filter(name);
        const FilterTable t(*f);
        const double peak = f->eval_1d(0.0f);
        std::uniform_real_distribution<float> u(-f->radius() * 1.05f, f->radius() * 1.05f);
        double max_err = 0;
        for (int i = 0; i < 100000; ++i) {
            const float x = u(rng);
            max_err = std::max(max_err, std::abs(double(t.eval_1d(x)) - f->eval_1d(x)));
        }
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.3g", max_err / peak);
        RecordProperty(std::string(name) + "_max_rel_err", buf);
        EXPECT_LE(max_err / peak, 1e-5) << name;
        // Interpolation bound h²/8·max|f''|: gaussian |f''| <= g(0)/σ², mitchell |M''| <= 4.
        if (std::string(name) == "gaussian") {
            EXPECT_GT(max_err / peak, 1e-8);  // the comparison is not vacuous
        }
    }
}

TEST(FilmFilter, BorderRule) {
    EXPECT_EQ(filter_border(0.5f), 0);
    EXPECT_EQ(filter_border(0.25f), 0);
    EXPECT_EQ(filter_border(0.0f), 0);
    EXPECT_EQ(filter_border(0.75f), 1);
    EXPECT_EQ(filter_border(1.0f), 1);
    EXPECT_EQ(filter_border(1.5f), 1);
    EXPECT_EQ(filter_border(1.6f), 2);
    EXPECT_EQ(filter_border(2.0f), 2);
    EXPECT_EQ(filter_border(2.5f), 2);
    EXPECT_EQ(filter_border(2.6f), 3);
}

// Splats samples from a window into a large buffer and checks that every touched pixel lies in
// the window grown by the border, and that the border is needed (some sample reaches it).
TEST(FilmFilter, BorderCoversEverySplatAndIsTight) {
    const IntRect image{0, 0, 64, 64};
    const IntRect window{24, 24, 32, 32};
    const FilmLayout layout = FilmLayout::aov();
    for (float r : {0.5f, 0.75f, 1.0f, 1.5f, 2.0f, 2.5f}) {
        auto f = make_filter("box", r);
        const Splatter sp(layout, *f, image);
        AccumBuffer buf(image, layout.channels());
        std::vector<float> xs{24.0f, 24.0f + 1e-4f, 31.9999f, std::nextafter(32.0f, 0.0f), 27.3f};
        for (float x : xs)
            for (float y : xs) {
                FilmSample s;
                s.px = x;
                s.py = y;
                s.aov = {1, 1, 1};
                sp.splat(s, buf);
            }
        const IntRect grown = window.expanded(sp.border());
        bool reached_x0 = false, reached_x1 = false;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x)
                if (buf.pixel(x, y)[layout.weight_channel()] != 0) {
                    EXPECT_TRUE(grown.contains(x, y)) << r << " " << x << "," << y;
                    reached_x0 |= x == grown.x0;
                    reached_x1 |= x == grown.x1 - 1;
                }
        EXPECT_TRUE(reached_x0 && reached_x1) << "border not tight for r = " << r;
    }
}

TEST(FilmFilter, BoxSplatsExactlyTheContainingPixel) {
    const FilmLayout layout = FilmLayout::aov();
    auto f = make_filter("box");
    const Splatter sp(layout, *f, {0, 0, 8, 8});
    for (float x : {3.0f, 3.5f, std::nextafter(4.0f, 0.0f), 3.25f}) {
        AccumBuffer buf({0, 0, 8, 8}, layout.channels());
        FilmSample s;
        s.px = x;
        s.py = 5.0f;
        sp.splat(s, buf);
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i)
                EXPECT_EQ(buf.pixel(i, j)[3], (i == 3 && j == 5) ? int64_t(1) << 32 : 0)
                    << x << " " << i << "," << j;
    }
}

}  // namespace
}  // namespace tessera
