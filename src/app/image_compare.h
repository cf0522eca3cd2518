// Image comparison for `tessera compare` and the golden suites: idiff-compatible error metrics
// and pass/warn/fail thresholds, a per-pixel z-test against a reference mean and variance, and an
// HTML report (error heatmap + the two images tonemapped side by side).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "film/exr_io.h"

namespace tessera {

/// Outcome, numerically equal to `idiff`'s exit codes (and `tessera compare`'s).
enum class CompareStatus : int {
    kPass = 0,
    kWarn = 1,
    kFail = 2,
    kSizeMismatch = 3,
    kUnreadable = 4,
};

/// "PASS", "WARNING", "FAILURE", "SIZE MISMATCH", "UNREADABLE".
const char* to_string(CompareStatus s);

/// idiff's thresholds (same names, same defaults as OpenImageIO 2.4's idiff). A channel value
/// "fails" when |a − b| > fail AND |a − b| / max(|a|, |b|) > fail_relative; a pixel fails when
/// any compared channel fails (likewise for warn). The image fails when more than fail_percent
/// % of the pixels fail or the largest error exceeds hard_fail; otherwise it warns when more
/// than warn_percent % of the pixels warn or the largest error exceeds hard_warn.
struct CompareThresholds {
    double fail = 1e-6;
    double fail_relative = 0;
    double fail_percent = 0;
    double hard_fail = std::numeric_limits<double>::infinity();
    double warn = 1e-6;
    double warn_relative = 0;
    double warn_percent = 0;
    double hard_warn = std::numeric_limits<double>::infinity();
};

/// Error statistics of A against B over the compared channels of every pixel.
struct CompareResult {
    CompareStatus status = CompareStatus::kPass;
    std::string message;                ///< why, for kSizeMismatch / kUnreadable
    std::vector<std::string> channels;  ///< the compared channels (names in A)
    int width = 0, height = 0;
    uint64_t values = 0;       ///< pixels × compared channels
    double mean_error = 0;     ///< mean |a − b| over all compared values
    double rms_error = 0;      ///< sqrt(mean (a − b)²)
    double max_error = 0;      ///< largest |a − b|
    int max_x = 0, max_y = 0;  ///< image coordinates of max_error
    std::string max_channel;   ///< channel of max_error
    /// 20·log10(peak / rms_error) dB, peak = the largest |value| of either image (as idiff 2.4);
    /// +inf when the images are equal.
    double psnr = 0;
    /// Relative MSE: mean of (a − b)² / (b² + 0.01), B taken as the reference (the ε = 0.01
    /// regularisation of Rousselle et al. and most denoising papers).
    double rel_mse = 0;
    uint64_t fail_pixels = 0, warn_pixels = 0;
    double fail_percent = 0, warn_percent = 0;  ///< of all pixels, in %
    uint64_t nonfinite = 0;                     ///< values where a or b is NaN/inf (they fail)
};

/// Options of the z-test (the method of Mitsuba 3's render tests, plus an aggregate test).
struct ZTestOptions {
    /// Family-wise significance level α of the per-value tests: each of the M = pixels ×
    /// channels tests uses the Šidák-corrected level 1 − (1 − α)^(1/M).
    double significance = 0.01;
    /// Samples per pixel of the test image A (the variance of its mean is σ²/test_spp).
    double test_spp = 0;
    /// Samples per pixel of the reference mean B (0: treat the reference as exact).
    double reference_spp = 0;
    /// Per-sample variances below this are raised to it (guards pixels where the K-run estimate
    /// saw no variance by chance). In the image's units squared.
    double variance_floor = 1e-10;
    /// The per-pixel test fails when more than this % of the values reject (a small allowance,
    /// as Mitsuba 3, for the heavy tails of a variance estimated from few independent runs).
    double max_reject_percent = 0.1;
    /// Also run the aggregate test per channel: Z_c = Σ(a − b) / sqrt(Σ var), which detects a
    /// small global bias (e.g. a 2 % scale) that no single pixel reveals. Valid when pixel
    /// errors are independent (box filter of radius ½: every sample lands in one pixel).
    bool aggregate = true;
};

struct ZTestResult {
    bool pass = true;
    uint64_t tests = 0;         ///< M = pixels × channels
    double alpha_per_test = 0;  ///< Šidák-corrected level
    double z_critical = 0;      ///< two-sided normal quantile of alpha_per_test
    uint64_t rejected = 0;      ///< values with |z| > z_critical
    double rejected_percent = 0;
    double max_abs_z = 0;
    int max_x = 0, max_y = 0;
    std::string max_channel;
    std::vector<double> channel_z;    ///< aggregate Z per channel (empty when not run)
    double aggregate_z_critical = 0;  ///< Šidák over the channels at the same α
    bool aggregate_pass = true;
    std::vector<float> z;  ///< |z| per pixel (max over channels), row-major
};

/// The channels of A to compare with B: `wanted` (names that must exist in both) when given;
/// otherwise A's channels that B has too, or, if none share a name but the counts are equal,
/// all channels by position. Returns pairs (index in A, index in B); empty when nothing matches.
std::vector<std::pair<int, int>> match_channels(const ImageData& a, const ImageData& b,
                                                const std::vector<std::string>& wanted = {});

/// Compares A against reference B over the data windows (which must have equal size; a
/// mismatch or no common channel gives kSizeMismatch). Pure function, thread-safe.
CompareResult compare_images(const ImageData& a, const ImageData& b, const CompareThresholds& t,
                             const std::vector<std::string>& channels = {});

/// z-test of image A (mean of test_spp samples) against reference mean B with per-sample
/// variance image V (same size, the same channel names as B or positionally matching):
/// z = (a − b) / sqrt(v · (1/test_spp + 1/reference_spp)), v = max(V, variance_floor).
/// Pass when the rejected share is within max_reject_percent and (if run) every aggregate
/// |Z_c| ≤ its critical value. Throws std::invalid_argument on size/channel mismatch or when
/// test_spp ≤ 0.
ZTestResult z_test(const ImageData& a, const ImageData& b, const ImageData& variance,
                   const ZTestOptions& options, const std::vector<std::string>& channels = {});

/// Two-sided standard normal quantile: the z with P(|Z| > z) = p (0 < p < 1).
double normal_two_sided_quantile(double p);

/// The hash `tessera hash` prints for an image: 64-bit FNV-1a over each channel name (with its
/// terminating NUL) and then the float bits of every pixel of the data window, channel-
/// interleaved — as 16 lower-case hex digits.
std::string image_hash_hex(const ImageData& image);

/// Writes the image as a FLOAT EXR (ZIP) with its channel names, data/display windows and
/// string attributes. Throws std::runtime_error naming the path.
void write_image_exr(const std::string& path, const ImageData& image);

/// ImageData holding the film as write_exr would store it (channels of film_readout).
ImageData image_from_film(const Film& film);

/// Writes `dir`/error.png (heatmap of the per-pixel error: max |a − b| over the compared
/// channels, or |z| when ztest is given; black 0 → yellow at the fail threshold or the critical
/// z, white beyond), `dir`/side_by_side.png (A | B, R,G,B or the first channel, tonemapped with
/// a shared exposure so that the 99th percentile maps to 0.8) and `dir`/index.html showing them
/// with every figure. Creates dir. Throws std::runtime_error on I/O errors.
void write_compare_report(const std::string& dir, const std::string& name_a,
                          const std::string& name_b, const ImageData& a, const ImageData& b,
                          const CompareResult& result, const CompareThresholds& t,
                          const ZTestResult* ztest = nullptr);

}  // namespace tessera
