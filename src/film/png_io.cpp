// Tonemapping (exposure, clamp / Reinhard / filmic, sRGB transfer) and 8-bit preview output
// through OpenImageIO.
#include "film/png_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "spectral/color.h"

namespace tessera {

TonemapOptions::Operator parse_tonemap_operator(const std::string& name) {
    if (name == "clamp") return TonemapOptions::Operator::kClamp;
    if (name == "reinhard") return TonemapOptions::Operator::kReinhard;
    if (name == "filmic") return TonemapOptions::Operator::kFilmic;
    throw std::invalid_argument("unknown tonemap operator '" + name +
                                "' (expected clamp, reinhard or filmic)");
}

float tonemap(float x, const TonemapOptions& o) {
    if (!(x > 0)) return 0.0f;  // also NaN
    switch (o.op) {
        case TonemapOptions::Operator::kClamp:
            return std::min(x, 1.0f);
        case TonemapOptions::Operator::kReinhard:
            return std::isinf(x) ? 1.0f : x / (1.0f + x);
        case TonemapOptions::Operator::kFilmic: {
            if (std::isinf(x)) return 1.0f;
            // Narkowicz 2015, "ACES Filmic Tone Mapping Curve": a rational fit of the ACES
            // RRT+ODT; its shoulder passes 1 near x ≈ 11.
            const float y = x * (2.51f * x + 0.03f) / (x * (2.43f * x + 0.59f) + 0.14f);
            return std::clamp(y, 0.0f, 1.0f);
        }
    }
    return 0.0f;
}

std::vector<uint8_t> tonemap_to_srgb8(const Film& film, const TonemapOptions& o) {
    const IntRect& r = film.region();
    const double scale = std::exp2(double(o.exposure));
    std::vector<uint8_t> px(size_t(r.width()) * r.height() * 3);
    size_t k = 0;
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const Vec3d rgb = film.pixel_rgb(x, y);
            for (int c = 0; c < 3; ++c) {
                const float e = srgb_encode(tonemap(float(rgb[c] * scale), o));
                px[k++] = uint8_t(std::lround(std::clamp(e, 0.0f, 1.0f) * 255.0f));
            }
        }
    }
    return px;
}

void write_png(const std::string& path, const Film& film, const TonemapOptions& options) {
    const std::vector<uint8_t> px = tonemap_to_srgb8(film, options);
    const IntRect& r = film.region();
    const std::string tmp = path + ".tmp";
    auto out = OIIO::ImageOutput::create(path);  // format chosen from the final extension
    if (!out) throw std::runtime_error("cannot write image '" + path + "': " + OIIO::geterror());
    OIIO::ImageSpec spec(r.width(), r.height(), 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::UINT8, px.data()) ||
        !out->close()) {
        const std::string err = out->geterror();
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw std::runtime_error("cannot write image '" + path + "': " + err);
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw std::runtime_error("cannot write image '" + path + "': rename failed");
    }
}

}  // namespace tessera
