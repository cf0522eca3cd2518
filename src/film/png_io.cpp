// Tonemapping (exposure, clamp / Reinhard / filmic, sRGB transfer) and 8-bit preview output:
// PNG through libpng, other formats through the lazily loaded OpenImageIO module.
#include "film/png_io.h"

#include <png.h>

#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "oiio/oiio_module.h"
#include "spectral/color.h"

namespace tessera {

namespace {

bool has_png_extension(const std::string& path) {
    if (path.size() < 4) return false;
    std::string ext = path.substr(path.size() - 4);
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".png";
}

/// 8-bit RGB PNG with an sRGB chunk (what OpenImageIO writes for oiio:ColorSpace sRGB);
/// false with *error set on failure.
bool write_png_rgb8(const std::string& path, int w, int h, const uint8_t* px, std::string* error) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) {
        *error = "cannot open for writing";
        return false;
    }
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        png_destroy_write_struct(&png, nullptr);
        std::fclose(f);
        *error = "libpng: out of memory";
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        std::fclose(f);
        *error = "libpng write error";
        return false;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    for (int y = 0; y < h; ++y)
        png_write_row(png, const_cast<png_bytep>(px + size_t(y) * size_t(w) * 3));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fclose(f) != 0) {
        *error = "close failed";
        return false;
    }
    return true;
}

}  // namespace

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
    std::string err;
    bool ok;
    if (has_png_extension(path)) {
        ok = write_png_rgb8(tmp, r.width(), r.height(), px.data(), &err);
    } else {
        oiio::OiioWrite w;
        w.format_path = path;  // format chosen from the final extension
        w.open_path = tmp;
        w.width = r.width();
        w.height = r.height();
        w.nchannels = 3;
        w.uint8 = true;
        w.pixels = px.data();
        w.attributes = {{"oiio:ColorSpace", "sRGB"}};
        ok = oiio::write(w, &err);
    }
    if (!ok) {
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
