// Build-time generator of one colour space's RGB → spectrum coefficient table (Jakob & Hanika
// 2019, the algorithm of pbrt-v4's rgb2spec_opt, reimplemented): writes the binary file that
// src/spectral/rgb_spectrum_table.cpp embeds.
//
// Why at build time: the four tables are 4 × 9.4 MB of float32 that barely compress (xz keeps
// 78 %), too much to commit; generating them costs 11–24 s of CPU per table here (sRGB 11 s,
// DCI-P3 12 s, Rec2020 16 s, ACES 24 s of user time on the 2-core development machine, with FMA
// instructions), about 40 s of wall time per build directory with -j2, once: they are rebuilt
// only when this file or its inputs change. This target does NOT link tessera_options, so the
// sanitizer build directories compile it optimised and uninstrumented.
//
// Usage: make_rgb_spectrum_table <spaces.csv> <space> <cmf.csv> <d65.csv> <aces_d60.csv> <out>
//   spaces.csv   data/color/rgb2spec_spaces.csv (illuminant, its divisor, both 3×3 matrices)
//   cmf.csv      data/cie/CIE_xyz_1931_2deg.csv (1 nm; read every 5 nm)
//   d65.csv      data/cie/CIE_std_illum_D65.csv (1 nm; read every 5 nm)
//   aces_d60.csv data/color/rgb2spec_aces_d60.csv (5 nm)
//
// Which pbrt-v4 table. pbrt-v4 builds rgb2spec_opt with its default flags (-O3 -march=native,
// GNU C++), so GCC contracts many a·b + c into fused multiply-adds on FMA-capable CPUs, and
// Gauss–Newton amplifies those last-bit differences in ill-conditioned cells: a build without
// contraction (clang ≥ 14, which pbrt-v4 builds with -ffp-contract=off, or a CPU without FMA)
// gives tables that differ in ~2 % of the entries (mostly at brightness below 0.003 and in wide
// gamuts), up to 2e-4 relative in spectra on the 9³ test grid. Tessera reproduces the common
// case, GCC on x86-64 with FMA: every multiply-add that GCC 12 fuses in rgb2spec_opt.cpp is an
// explicit std::fma here (exactly rounded everywhere), every other one is plain, and contraction
// is off (-ffp-contract=off), so the tables do not depend on the machine that builds Tessera. All
// four were verified bit-identical to those of a pbrt-v4 5f7a606 build (GCC 12.2, Release,
// -march=native) on 2026-12-21; replacing the std::fma by plain operations gives the
// uncontracted variant, also verified bit-identical.
//
// The algorithm (double precision, in this order):
//  * Spectral data: 95 samples every 5 nm over 360–830 nm, linearly interpolated; the illuminant
//    samples are divided by the space's divisor (≈ Σȳ·S, so white has Y ≈ 1).
//  * Quadrature: 283 points λ_i = 360 + i·h, h = 470/282, composite Simpson 3/8 weights
//    (3h/8 · {1, 3, 3, 2, 3, 3, 2, …, 3, 3, 1}); per point the weights w_k(λ_i) =
//    Σ_j M_xyz→rgb[k][j]·x̄ȳz̄_j(λ_i)·S(λ_i)·weight_i, and the white point W = Σ x̄ȳz̄·S·weight.
//  * Model: ρ(λ) = s(c0 t² + c1 t + c2), t = (λ − 360)/470, s(x) = ½ x/√(1+x²) + ½; its RGB is
//    Σ_i w(λ_i)·ρ(λ_i).
//  * Residual: CIELAB of the target minus CIELAB of the model's RGB, both through M_rgb→xyz and
//    the white W (f(t) = ∛t above (6/29)³, else t/(3·(6/29)²) + 4/29).
//  * Gauss–Newton, at most 15 steps: Jacobian by central differences (±1e-4 on each
//    coefficient), solve J·Δ = residual by LU with partial pivoting (pivot < 1e-15 is fatal),
//    c ← c − Δ; if max(c0, c1, c2) > 200 all three are scaled by 200/max; stop once the squared
//    residual norm measured before the step is below 1e-6.
//  * Grid: res = 64 per axis; for each largest component l ∈ {r, g, b} and each pair (x, y) =
//    (i, j)/63 of the other two ratios ((l+1) mod 3 gets x, (l+2) mod 3 gets y), the brightness
//    b_k = float(smoothstep(smoothstep(k/63))) (smoothstep(u) = u²(3 − 2u)) is walked from
//    k = 12 (= res/5) up to 63 and again, from zero coefficients, from 12 down to 0, each solve
//    starting at the previous one's coefficients (zero at k = 12); the target is
//    rgb[l] = b_k, rgb[l+1] = x·b_k, rgb[l+2] = y·b_k.
//  * Stored coefficients are those of λ in nm: (c0/470², c1/470 − 2·c0·360/470²,
//    c2 − c1·360/470 + c0·(360/470)²), rounded to float.
//
// Output <out> (native little-endian): "TSRGB2S1", uint32 res, uint32 0, float scale[res],
// float coeffs[3][res][res][res][3] indexed [l][k][j][i][c]; and <out>.inc (size, checksum).
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

constexpr int kRes = 64;
constexpr double kLambdaMin = 360.0, kLambdaMax = 830.0;
constexpr int kCoarse = 95;                   // 5 nm samples
constexpr int kFine = (kCoarse - 1) * 3 + 1;  // 283 quadrature points
constexpr double kEps = 1e-4;                 // finite-difference step
constexpr int kLanes = 8;                     // base + 6 perturbed evaluations, one spare

using Mat3 = std::array<std::array<double, 3>, 3>;

// a·b + c with one rounding, where GCC fuses pbrt-v4's expression (see the top of this file).
inline double fmad(double a, double b, double c) { return std::fma(a, b, c); }

[[noreturn]] void die(const std::string& msg) {
    std::fprintf(stderr, "make_rgb_spectrum_table: %s\n", msg.c_str());
    std::exit(1);
}

// Rows of numbers/words from a CSV file; '#' lines and blank lines skipped.
std::vector<std::vector<std::string>> read_csv(const std::string& path) {
    std::ifstream in(path);
    if (!in) die("cannot open " + path);
    std::vector<std::vector<std::string>> rows;
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) cells.push_back(cell);
        rows.push_back(std::move(cells));
    }
    return rows;
}

double number(const std::string& s, const std::string& where) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(v))
        die(where + ": \"" + s + "\" is not a number");
    return v;
}

// Column `col` of a table with wavelengths in column 0, read at 360, 365, …, 830 nm.
std::array<double, kCoarse> every_5nm(const std::string& path, int col) {
    std::map<long, double> by_nm;
    for (const auto& r : read_csv(path)) {
        if (int(r.size()) <= col)
            die(path + ": a row has fewer than " + std::to_string(col + 1) + " columns");
        const double l = number(r[0], path);
        if (l == std::floor(l)) by_nm[long(l)] = number(r[size_t(col)], path);
    }
    std::array<double, kCoarse> out{};
    for (int i = 0; i < kCoarse; ++i) {
        const auto it = by_nm.find(360 + 5 * i);
        if (it == by_nm.end()) die(path + ": no value at " + std::to_string(360 + 5 * i) + " nm");
        out[size_t(i)] = it->second;
    }
    return out;
}

// Linear interpolation of a 5 nm table, clamped to its first/last interval.
double interp5(const std::array<double, kCoarse>& data, double lambda) {
    double x = lambda - kLambdaMin;
    x *= (kCoarse - 1) / (kLambdaMax - kLambdaMin);
    const int o = std::clamp(int(x), 0, kCoarse - 2);
    const double w = x - o;
    return fmad(1.0 - w, data[size_t(o)], w * data[size_t(o) + 1]);
}

struct Space {
    Mat3 rgb_from_xyz{}, xyz_from_rgb{};
    std::array<std::array<double, kFine>, 3> weights{};  // w_k(λ_i)
    std::array<double, 3> white{};
    std::array<double, kFine> t{};  // (λ_i − 360)/470
};

double lab_f(double t) {
    constexpr double d = 6.0 / 29.0;
    return t > d * d * d ? std::cbrt(t) : t / (d * d * 3.0) + 4.0 / 29.0;
}

// In-place: linear RGB of the space → CIELAB relative to the space's white.
void to_lab(const Space& sp, double* p) {
    // X = p2·M02 + ((0 + p0·M00) + p1·M01): pbrt-v4's build vectorises the first two products,
    // so GCC fuses only the last one.
    double xyz[3];
    for (int r = 0; r < 3; ++r) {
        const auto& m = sp.xyz_from_rgb[size_t(r)];
        xyz[r] = fmad(p[2], m[2], (0.0 + p[0] * m[0]) + p[1] * m[1]);
    }
    const double fx = lab_f(xyz[0] / sp.white[0]), fy = lab_f(xyz[1] / sp.white[1]),
                 fz = lab_f(xyz[2] / sp.white[2]);
    p[0] = fmad(116.0, fy, -16.0);
    p[1] = 500.0 * (fx - fy);
    p[2] = 200.0 * (fy - fz);
}

// Residuals LAB(target) − LAB(model(c_e)) for kLanes coefficient sets at once (one pass over the
// quadrature points; each lane's arithmetic is the scalar one, in the same order). Nearly all the
// run time is here: an FMA clone inlines the fused multiply-adds (the default one calls libm's
// fma, exact too but several times slower).
#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__)
__attribute__((target_clones("fma", "default")))
#endif
void residuals(const Space& sp, const double (&c)[kLanes][3], const double* target_lab,
               double (&res)[kLanes][3]) {
    double acc[3][kLanes] = {};
    for (int i = 0; i < kFine; ++i) {
        const double t = sp.t[size_t(i)];
        const double w0 = sp.weights[0][size_t(i)], w1 = sp.weights[1][size_t(i)],
                     w2 = sp.weights[2][size_t(i)];
        double s[kLanes];
        for (int e = 0; e < kLanes; ++e) {
            const double x = fmad(fmad(c[e][0], t, c[e][1]), t, c[e][2]);
            s[e] = 0.5 * x / std::sqrt(fmad(x, x, 1.0)) + 0.5;
        }
        for (int e = 0; e < kLanes; ++e) acc[0][e] = fmad(w0, s[e], acc[0][e]);
        for (int e = 0; e < kLanes; ++e) acc[1][e] = fmad(w1, s[e], acc[1][e]);
        for (int e = 0; e < kLanes; ++e) acc[2][e] = fmad(w2, s[e], acc[2][e]);
    }
    for (int e = 0; e < kLanes; ++e) {
        double p[3] = {acc[0][e], acc[1][e], acc[2][e]};
        to_lab(sp, p);
        for (int k = 0; k < 3; ++k) res[e][k] = target_lab[k] - p[k];
    }
}

// Solves a·x = b (3×3) by LU with partial pivoting (first largest pivot); false when a pivot's
// magnitude is below 1e-15.
bool lu_solve(double a[3][3], const double b[3], double x[3]) {
    int perm[3] = {0, 1, 2};
    for (int i = 0; i < 3; ++i) {
        double best = 0.0;
        int piv = i;
        for (int r = i; r < 3; ++r)
            if (std::fabs(a[r][i]) > best) {
                best = std::fabs(a[r][i]);
                piv = r;
            }
        if (best < 1e-15) return false;
        if (piv != i) {
            std::swap(perm[i], perm[piv]);
            for (int k = 0; k < 3; ++k) std::swap(a[i][k], a[piv][k]);
        }
        for (int r = i + 1; r < 3; ++r) {
            a[r][i] /= a[i][i];
            for (int k = i + 1; k < 3; ++k) a[r][k] = fmad(-a[r][i], a[i][k], a[r][k]);
        }
    }
    for (int i = 0; i < 3; ++i) {
        x[i] = b[perm[i]];
        for (int k = 0; k < i; ++k) x[i] = fmad(-a[i][k], x[k], x[i]);
    }
    for (int i = 2; i >= 0; --i) {
        for (int k = i + 1; k < 3; ++k) x[i] = fmad(-a[i][k], x[k], x[i]);
        x[i] = x[i] / a[i][i];
    }
    return true;
}

void gauss_newton(const Space& sp, const double rgb[3], double coeffs[3]) {
    double target_lab[3] = {rgb[0], rgb[1], rgb[2]};
    to_lab(sp, target_lab);
    for (int it = 0; it < 15; ++it) {
        // Lane 0: the coefficients; lanes 1+2m / 2+2m: coefficient m − ε / + ε; lane 7 spare.
        double c[kLanes][3];
        for (auto& lane : c)
            for (int m = 0; m < 3; ++m) lane[m] = coeffs[m];
        for (int m = 0; m < 3; ++m) {
            c[1 + 2 * m][m] -= kEps;
            c[2 + 2 * m][m] += kEps;
        }
        double r[kLanes][3];
        residuals(sp, c, target_lab, r);
        double jac[3][3];
        for (int m = 0; m < 3; ++m)
            for (int k = 0; k < 3; ++k)
                jac[k][m] = (r[2 + 2 * m][k] - r[1 + 2 * m][k]) * 1.0 / (2 * kEps);
        double step[3];
        if (!lu_solve(jac, r[0], step)) {
            char buf[256];
            std::snprintf(buf, sizeof buf, "singular Jacobian at rgb (%g, %g, %g), c (%g, %g, %g)",
                          rgb[0], rgb[1], rgb[2], coeffs[0], coeffs[1], coeffs[2]);
            die(buf);
        }
        double norm2 = 0.0;
        for (int m = 0; m < 3; ++m) {
            coeffs[m] -= step[m];
            norm2 = fmad(r[0][m], r[0][m], norm2);
        }
        const double mx = std::max(std::max(coeffs[0], coeffs[1]), coeffs[2]);
        if (mx > 200)
            for (int m = 0; m < 3; ++m) coeffs[m] *= 200 / mx;
        if (norm2 < 1e-6) break;
    }
}

Space load_space(const std::string& spaces_csv, const std::string& name, const std::string& cmf,
                 const std::string& d65, const std::string& aces_d60) {
    const auto rows = read_csv(spaces_csv);
    const std::vector<std::string>* row = nullptr;
    for (const auto& r : rows)
        if (!r.empty() && r[0] == name) row = &r;
    if (!row) die(spaces_csv + ": no colour space \"" + name + "\"");
    if (row->size() != 21) die(spaces_csv + ": row \"" + name + "\" needs 21 columns");
    Space sp;
    const double divisor = number((*row)[2], spaces_csv);
    for (int k = 0; k < 9; ++k) {
        sp.rgb_from_xyz[size_t(k / 3)][size_t(k % 3)] = number((*row)[size_t(3 + k)], spaces_csv);
        sp.xyz_from_rgb[size_t(k / 3)][size_t(k % 3)] = number((*row)[size_t(12 + k)], spaces_csv);
    }
    std::array<double, kCoarse> illum;
    if ((*row)[1] == "d65")
        illum = every_5nm(d65, 1);
    else if ((*row)[1] == "aces-d60")
        illum = every_5nm(aces_d60, 1);
    else
        die(spaces_csv + ": unknown illuminant \"" + (*row)[1] + "\"");
    for (double& v : illum) v = v / divisor;
    const std::array<std::array<double, kCoarse>, 3> bar = {every_5nm(cmf, 1), every_5nm(cmf, 2),
                                                            every_5nm(cmf, 3)};

    const double h = (kLambdaMax - kLambdaMin) / (kFine - 1);
    for (int i = 0; i < kFine; ++i) {
        const double lambda = fmad(double(i), h, kLambdaMin);
        const double xyz[3] = {interp5(bar[0], lambda), interp5(bar[1], lambda),
                               interp5(bar[2], lambda)};
        const double s = interp5(illum, lambda);
        double weight = 3.0 / 8.0 * h;
        if (i == 0 || i == kFine - 1)
            ;
        else if ((i - 1) % 3 == 2)
            weight *= 2.0;
        else
            weight *= 3.0;
        sp.t[size_t(i)] = (lambda - kLambdaMin) / (kLambdaMax - kLambdaMin);
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j)
                sp.weights[size_t(k)][size_t(i)] =
                    fmad(sp.rgb_from_xyz[size_t(k)][size_t(j)] * xyz[j] * s, weight,
                         sp.weights[size_t(k)][size_t(i)]);
        for (int k = 0; k < 3; ++k)
            sp.white[size_t(k)] = fmad(xyz[k] * s, weight, sp.white[size_t(k)]);
    }
    return sp;
}

double smoothstep(double x) { return x * x * fmad(-2.0, x, 3.0); }

}  // namespace

int main(int argc, char** argv) {
    if (argc != 7) {
        std::fprintf(stderr,
                     "usage: make_rgb_spectrum_table <spaces.csv> <space> <cmf.csv> <d65.csv> "
                     "<aces_d60.csv> <out>\n");
        return 2;
    }
    const Space sp = load_space(argv[1], argv[2], argv[3], argv[4], argv[5]);

    std::vector<float> scale(kRes);
    for (int k = 0; k < kRes; ++k)
        scale[size_t(k)] = float(smoothstep(smoothstep(k / double(kRes - 1))));
    std::vector<float> out(size_t(3) * kRes * kRes * kRes * 3);

    // One column (l, j, i) is a continuation along k; columns are independent.
    auto column = [&](int l, int j, int i) {
        const double x = i / double(kRes - 1), y = j / double(kRes - 1);
        auto solve = [&](int k, double coeffs[3]) {
            const double b = double(scale[size_t(k)]);
            double rgb[3];
            rgb[l] = b;
            rgb[(l + 1) % 3] = x * b;
            rgb[(l + 2) % 3] = y * b;
            gauss_newton(sp, rgb, coeffs);
            constexpr double l0 = 360.0, inv_w = 1.0 / (830.0 - 360.0);
            const double a = coeffs[0], bb = coeffs[1], c = coeffs[2];
            float* o = &out[3 * ((size_t(l * kRes + k) * kRes + size_t(j)) * kRes + size_t(i))];
            o[0] = float(a * (inv_w * inv_w));
            o[1] = float(fmad(bb, inv_w, -(2 * a * l0 * (inv_w * inv_w))));
            o[2] = float(fmad(a, (l0 * inv_w) * (l0 * inv_w), fmad(-(bb * l0), inv_w, c)));
        };
        const int start = kRes / 5;
        double coeffs[3] = {0, 0, 0};
        for (int k = start; k < kRes; ++k) solve(k, coeffs);
        coeffs[0] = coeffs[1] = coeffs[2] = 0;
        for (int k = start; k >= 0; --k) solve(k, coeffs);
    };
    const int n_threads = int(std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::thread> pool;
    for (int t = 0; t < n_threads; ++t)
        pool.emplace_back([&, t] {
            for (int line = t; line < 3 * kRes; line += n_threads)
                for (int i = 0; i < kRes; ++i) column(line / kRes, line % kRes, i);
        });
    for (auto& th : pool) th.join();

    std::vector<unsigned char> bytes(16 + 4 * (scale.size() + out.size()));
    const std::uint32_t header[2] = {kRes, 0};
    std::memcpy(bytes.data(), "TSRGB2S1", 8);
    std::memcpy(bytes.data() + 8, header, 8);
    std::memcpy(bytes.data() + 16, scale.data(), 4 * scale.size());
    std::memcpy(bytes.data() + 16 + 4 * scale.size(), out.data(), 4 * out.size());
    std::uint64_t fnv = 0xcbf29ce484222325ull;  // FNV-1a 64
    for (unsigned char b : bytes) fnv = (fnv ^ b) * 0x100000001b3ull;

    // The .inc beside the table states its size and checksum as C++ constants: the embedding
    // source includes it, so a changed table changes that source's preprocessed text (compiler
    // caches do not see files pulled in by the assembler's .incbin).
    std::string ident = argv[2];
    for (char& ch : ident)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    char inc[512];
    std::snprintf(inc, sizeof inc,
                  "// Generated by tools/make_rgb_spectrum_table.cpp for \"%s\"; do not edit.\n"
                  "#pragma once\nnamespace tessera::rgb_tables {\n"
                  "inline constexpr unsigned long long k_%s_bytes = %zuull;\n"
                  "inline constexpr unsigned long long k_%s_fnv1a = 0x%016llxull;\n"
                  "}  // namespace tessera::rgb_tables\n",
                  argv[2], ident.c_str(), bytes.size(), ident.c_str(), (unsigned long long)fnv);

    const std::string path = argv[6];
    auto write = [](const std::string& file, const void* data, size_t n) {
        const std::string tmp = file + ".tmp";
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) die("cannot write " + tmp);
        const bool ok = std::fwrite(data, 1, n, f) == n;
        if (std::fclose(f) != 0 || !ok || std::rename(tmp.c_str(), file.c_str()) != 0)
            die("cannot write " + file);
    };
    write(path, bytes.data(), bytes.size());
    write(path + ".inc", inc, std::strlen(inc));
    return 0;
}
