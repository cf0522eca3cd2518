// `tessera compare A B`: idiff-compatible image comparison (thresholds and exit codes), the
// z-test against a reference mean + variance (--variance), an HTML report (--report), and
// --make-variance, which turns K independent runs into the per-sample variance image.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/commands.h"
#include "app/image_compare.h"

namespace tessera {

namespace {

struct CompareOptions {
    std::vector<std::string> images;
    CompareThresholds t;
    std::string channels;
    std::string variance;
    double spp = 0, reference_spp = 0;
    ZTestOptions z;
    std::string report;
    std::string make_variance;
    bool quiet = false;
};

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) v.push_back(item);
    return v;
}

double attribute_number(const ImageData& im, const std::string& name) {
    const auto it = im.attributes.find(name);
    if (it == im.attributes.end()) return 0;
    try {
        return std::stod(it->second);
    } catch (const std::exception&) {
        return 0;
    }
}

/// Default channel set: what both images share, minus Tessera's weight channel W (Σ filter
/// weight grows with spp, so it differs between any two renders of different length).
std::vector<std::string> default_channels(const ImageData& a, const ImageData& b) {
    std::vector<std::string> v;
    for (const auto& c : a.channels)
        if (b.channel_index(c) >= 0 && c != "W") v.push_back(c);
    return v;
}

/// Per-sample variance from K ≥ 2 runs of n spp each (independent seeds or sample ranges):
/// σ² = n · Σ(x_k − x̄)² / (K − 1), per pixel and channel (two-pass, so no cancellation).
int make_variance(const CompareOptions& o) {
    std::vector<ImageData> runs;
    try {
        for (const auto& p : o.images) runs.push_back(read_image(p));
    } catch (const std::exception& e) {
        std::cerr << "tessera compare: error: " << e.what() << "\n";
        return 4;
    }
    if (runs.size() < 2) {
        std::cerr << "tessera compare: error: --make-variance needs at least 2 runs\n";
        return 2;
    }
    double n = o.spp > 0 ? o.spp : attribute_number(runs[0], "tessera:spp");
    if (!(n > 0)) {
        std::cerr << "tessera compare: error: the runs' spp is unknown (give --spp)\n";
        return 2;
    }
    const ImageData& r0 = runs[0];
    for (const auto& r : runs)
        if (r.width != r0.width || r.height != r0.height || r.channels != r0.channels) {
            std::cerr << "tessera compare: error: the runs differ in size or channels\n";
            return 3;
        }
    ImageData v = r0;
    const double k = double(runs.size());
    for (size_t i = 0; i < v.pixels.size(); ++i) {
        double mean = 0;
        for (const auto& r : runs) mean += r.pixels[i];
        mean /= k;
        double ss = 0;
        for (const auto& r : runs) ss += (r.pixels[i] - mean) * (r.pixels[i] - mean);
        v.pixels[i] = float(n * ss / (k - 1));
    }
    v.attributes.clear();
    v.attributes["tessera:variance"] = "per-sample";
    v.attributes["tessera:variance_runs"] = std::to_string(runs.size());
    v.attributes["tessera:variance_run_spp"] = fmt::format("{}", n);
    v.attributes["tessera:reference_spp"] = fmt::format("{}", n * k);
    try {
        write_image_exr(o.make_variance, v);
    } catch (const std::exception& e) {
        std::cerr << "tessera compare: error: " << e.what() << "\n";
        return 2;
    }
    if (!o.quiet)
        std::cout << fmt::format("wrote {}: per-sample variance from {} runs of {} spp\n",
                                 o.make_variance, runs.size(), n);
    return 0;
}

int run_compare(const CompareOptions& o) {
    if (!o.make_variance.empty()) return make_variance(o);
    if (o.images.size() != 2) {
        std::cerr << "tessera compare: error: give two images, A (test) and B (reference)\n";
        return 2;
    }
    ImageData a, b, var;
    try {
        a = read_image(o.images[0]);
        b = read_image(o.images[1]);
        if (!o.variance.empty()) var = read_image(o.variance);
    } catch (const std::exception& e) {
        std::cerr << "tessera compare: error: " << e.what() << "\n";
        return 4;
    }
    std::vector<std::string> channels = split(o.channels);
    if (channels.empty()) channels = default_channels(a, b);
    CompareResult r = compare_images(a, b, o.t, channels);
    if (r.status == CompareStatus::kSizeMismatch) {
        std::cout << "tessera compare: " << to_string(r.status) << ": " << r.message << "\n";
        return int(r.status);
    }
    std::cout << fmt::format("Comparing \"{}\" and \"{}\" ({}x{}, channels", o.images[0],
                             o.images[1], r.width, r.height);
    for (const auto& c : r.channels) std::cout << " " << c;
    std::cout << ")\n";
    std::cout << fmt::format(
        "  Mean error = {:.6g}\n  RMS error = {:.6g}\n  Peak SNR = {:.6g}\n"
        "  Max error  = {:.6g} @ ({}, {}, {})\n  Relative MSE = {:.6g}\n",
        r.mean_error, r.rms_error, r.psnr, r.max_error, r.max_x, r.max_y, r.max_channel, r.rel_mse);
    std::cout << fmt::format("  {} pixels ({:.4g}%) over {}\n  {} pixels ({:.4g}%) over {}\n",
                             r.warn_pixels, r.warn_percent, o.t.warn, r.fail_pixels, r.fail_percent,
                             o.t.fail);
    if (r.nonfinite) std::cout << fmt::format("  {} non-finite values\n", r.nonfinite);
    CompareStatus status = r.status;
    std::unique_ptr<ZTestResult> zt;
    if (!o.variance.empty()) {
        ZTestOptions z = o.z;
        z.test_spp = o.spp > 0 ? o.spp : attribute_number(a, "tessera:spp");
        z.reference_spp =
            o.reference_spp > 0 ? o.reference_spp : attribute_number(var, "tessera:reference_spp");
        try {
            zt = std::make_unique<ZTestResult>(z_test(a, b, var, z, channels));
        } catch (const std::exception& e) {
            std::cerr << "tessera compare: error: " << e.what() << "\n";
            return std::string(e.what()).find("sizes") != std::string::npos ? 3 : 2;
        }
        std::cout << fmt::format(
            "  z-test: test spp {}, reference spp {}, {} tests at Šidák level {:.3g} "
            "(|z| > {:.3f}): {} rejected ({:.4g}%, allowed {}%), max |z| {:.3f} @ ({}, {}, {})\n",
            z.test_spp, z.reference_spp > 0 ? fmt::format("{}", z.reference_spp) : "exact",
            zt->tests, zt->alpha_per_test, zt->z_critical, zt->rejected, zt->rejected_percent,
            z.max_reject_percent, zt->max_abs_z, zt->max_x, zt->max_y, zt->max_channel);
        if (!zt->channel_z.empty()) {
            std::cout << fmt::format("  aggregate Z per channel (|Z| > {:.3f} fails):",
                                     zt->aggregate_z_critical);
            for (size_t k = 0; k < zt->channel_z.size(); ++k)
                std::cout << fmt::format(" {}={:.3f}", r.channels[k], zt->channel_z[k]);
            std::cout << "\n";
        }
        status = zt->pass ? CompareStatus::kPass : CompareStatus::kFail;
    }
    if (!o.report.empty()) {
        try {
            write_compare_report(o.report, o.images[0], o.images[1], a, b, r, o.t, zt.get());
            std::cout << "  report: " << o.report << "/index.html\n";
        } catch (const std::exception& e) {
            std::cerr << "tessera compare: error: " << e.what() << "\n";
            return 2;
        }
    }
    std::cout << to_string(status) << "\n";
    return int(status);
}

}  // namespace

Command add_compare_command(CLI::App& app) {
    auto opts = std::make_shared<CompareOptions>();
    CompareOptions& o = *opts;
    CLI::App* sub = app.add_subcommand(
        "compare",
        "Compare image A (test) with B (reference); exit 0 pass, 1 warn, 2 fail, "
        "3 size mismatch, 4 unreadable (as idiff)");
    sub->add_option("images", o.images, "A B (with --make-variance: the K runs)")->required();
    sub->add_option("--fail", o.t.fail, "Fail threshold on |a - b| (1e-6)");
    sub->add_option("--failrelative", o.t.fail_relative,
                    "Relative fail threshold: |a - b| / max(|a|, |b|) (0)");
    sub->add_option("--failpercent", o.t.fail_percent, "Allow this % of pixels to fail (0)");
    sub->add_option("--hardfail", o.t.hard_fail, "Fail if any error exceeds this (inf)");
    sub->add_option("--warn", o.t.warn, "Warn threshold on |a - b| (1e-6)");
    sub->add_option("--warnrelative", o.t.warn_relative, "Relative warn threshold (0)");
    sub->add_option("--warnpercent", o.t.warn_percent, "Allow this % of pixels to warn (0)");
    sub->add_option("--hardwarn", o.t.hard_warn, "Warn if any error exceeds this (inf)");
    sub->add_option("--channels", o.channels,
                    "Comma-separated channels to compare (default: all shared but W)");
    sub->add_option("--variance", o.variance,
                    "Per-sample variance of B: z-test instead of the thresholds decides");
    sub->add_option("--spp", o.spp,
                    "Samples per pixel of A (default: its tessera:spp attribute); with "
                    "--make-variance, of each run");
    sub->add_option("--reference-spp", o.reference_spp,
                    "Samples per pixel of B (default: the variance's tessera:reference_spp)");
    sub->add_option("--significance", o.z.significance, "z-test family-wise level (0.01)");
    sub->add_option("--variance-floor", o.z.variance_floor, "Smallest per-sample variance (1e-10)");
    sub->add_option("--zfailpercent", o.z.max_reject_percent,
                    "Allow this % of z-tests to reject (0.1)");
    sub->add_flag("!--no-aggregate", o.z.aggregate,
                  "Skip the aggregate (whole-image, per-channel) z-test");
    sub->add_option("--report", o.report, "Write DIR/index.html, error.png, side_by_side.png");
    sub->add_option("--make-variance", o.make_variance,
                    "Write the per-sample variance of the given runs to this EXR and exit");
    sub->add_flag("--quiet", o.quiet, "Less output");
    return {sub, [opts] { return run_compare(*opts); }};
}

}  // namespace tessera
