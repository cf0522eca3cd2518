// Checkerboard and image textures; image files are read with OpenImageIO and a lookup's filtered
// RGB becomes a spectrum through the sRGB RGB → spectrum table (see ImageSpectrumTexture).
#include "materials/textures.h"


#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "film/image_file.h"
#include "oiio/oiio_module.h"
#include "spectral/rgb_spectrum.h"

namespace tessera {

namespace {

float srgb_to_linear(float v) {
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

int positive_mod(int a, int b) {
    const int m = a % b;
    return m < 0 ? m + b : m;
}

}  // namespace

SampledSpectrum CheckerboardTexture::eval(const SurfacePoint& sp,
                                          const SampledWavelengths& wl) const {
    const Vec2f st = map_.map(sp.uv);
    const auto parity = (std::int64_t(std::floor(st.x)) + std::int64_t(std::floor(st.y))) & 1;
    return parity == 0 ? tex1_->eval(sp, wl) : tex2_->eval(sp, wl);
}

SampledSpectrum MixTexture::eval(const SurfacePoint& sp, const SampledWavelengths& wl) const {
    // pbrt-v4 skips the texture whose weight is 0 (it may be expensive or undefined there).
    const float a = amount_->eval(sp, wl)[0];
    if (a == 0) return tex1_->eval(sp, wl);
    if (a == 1) return tex2_->eval(sp, wl);
    return tex1_->eval(sp, wl) * (1 - a) + tex2_->eval(sp, wl) * a;
}

SampledSpectrum BilerpTexture::eval(const SurfacePoint& sp, const SampledWavelengths& wl) const {
    const Vec2f st = map_.map(sp.uv);
    return v00_->eval(sp, wl) * ((1 - st.x) * (1 - st.y)) + v10_->eval(sp, wl) * (st.x * (1 - st.y)) +
           v01_->eval(sp, wl) * ((1 - st.x) * st.y) + v11_->eval(sp, wl) * (st.x * st.y);
}

std::optional<WrapMode> parse_wrap_mode(const std::string& s) {
    if (s == "repeat") return WrapMode::kRepeat;
    if (s == "black") return WrapMode::kBlack;
    if (s == "clamp") return WrapMode::kClamp;
    return std::nullopt;
}

std::optional<ColorEncoding> ColorEncoding::parse(const std::string& s) {
    ColorEncoding e;
    if (s == "sRGB") {
        e.kind = Kind::kSrgb;
    } else if (s == "linear") {
        e.kind = Kind::kLinear;
    } else if (s.rfind("gamma ", 0) == 0) {
        try {
            size_t used = 0;
            e.gamma = std::stof(s.substr(6), &used);
            if (used != s.size() - 6 || !(e.gamma > 0)) return std::nullopt;
        } catch (const std::exception&) {
            return std::nullopt;
        }
        e.kind = Kind::kGamma;
    } else {
        return std::nullopt;
    }
    return e;
}

float ColorEncoding::to_linear(float v) const {
    switch (kind) {
        case Kind::kLinear:
            return v;
        case Kind::kSrgb:
            return srgb_to_linear(v);
        case Kind::kGamma:
            return std::pow(std::max(0.0f, v), gamma);
    }
    return v;
}

RgbImage read_rgb_image(const std::string& path, const ColorEncoding& encoding) {
    oiio::OiioImage spec;
    std::string err;
    if (!read_image_file(path, &spec, &err))
        throw std::runtime_error("cannot read image '" + path + "': " + err);
    const int nc = int(spec.channels.size());
    if (spec.width <= 0 || spec.height <= 0 || nc <= 0)
        throw std::runtime_error("image '" + path + "' is empty");
    const std::vector<float>& px = spec.pixels;
    if (px.size() != size_t(spec.width) * size_t(spec.height) * size_t(nc))
        throw std::runtime_error("cannot read image '" + path + "': pixel data does not match " +
                                 std::to_string(spec.width) + "x" + std::to_string(spec.height));
    // A NaN or infinite texel has no spectrum (the RGB-to-spectrum lookup would turn it into an
    // out-of-range integer); refuse the file, naming the first one (of the channels used).
    const size_t used = nc >= 3 ? 3 : 1;
    for (size_t i = 0; i < px.size(); ++i) {
        if (i % size_t(nc) < used && !std::isfinite(px[i])) {
            const size_t texel = i / size_t(nc);
            throw std::runtime_error(
                "image '" + path + "': texel (" + std::to_string(texel % size_t(spec.width)) +
                ", " + std::to_string(texel / size_t(spec.width)) + ") channel " +
                std::to_string(i % size_t(nc)) + " is " + (std::isnan(px[i]) ? "NaN" : "infinite") +
                "; a texture needs finite values");
        }
    }
    // Integer formats hold encoded code values (OIIO normalises them to [0, 1]); float formats
    // are scene-linear already.
    const bool decode = !spec.float_format;
    RgbImage img;
    img.width = spec.width;
    img.height = spec.height;
    img.rgb.resize(size_t(img.width) * size_t(img.height) * 3);
    for (size_t i = 0; i < size_t(img.width) * size_t(img.height); ++i) {
        const float* p = &px[i * size_t(nc)];
        for (int c = 0; c < 3; ++c) {
            const float v = nc >= 3 ? p[c] : p[0];
            img.rgb[3 * i + size_t(c)] = decode ? encoding.to_linear(v) : v;
        }
    }
    return img;
}

ImageSpectrumTexture::ImageSpectrumTexture(const RgbImage& image, const ImageTextureOptions& opt)
    : w_(image.width), h_(image.height), opt_(opt) {
    if (w_ <= 0 || h_ <= 0 || image.rgb.size() != size_t(w_) * size_t(h_) * 3)
        throw std::invalid_argument("ImageSpectrumTexture: malformed image");
    const size_t n = size_t(w_) * size_t(h_);
    rgb_.resize(n * 3);
    for (size_t i = 0; i < n * 3; ++i) {
        float v = image.rgb[i] * opt.scale;
        if (opt.invert) v = std::max(0.0f, 1 - v);
        rgb_[i] = v;
    }
}

bool ImageSpectrumTexture::wrap(int& x, int& y) const {
    switch (opt_.wrap) {
        case WrapMode::kRepeat:
            x = positive_mod(x, w_);
            y = positive_mod(y, h_);
            return true;
        case WrapMode::kClamp:
            x = std::clamp(x, 0, w_ - 1);
            y = std::clamp(y, 0, h_ - 1);
            return true;
        case WrapMode::kBlack:
            return x >= 0 && x < w_ && y >= 0 && y < h_;
    }
    return false;
}

int ImageSpectrumTexture::footprint(const Vec2f& uv, int (&xs)[4], int (&ys)[4],
                                    float (&ws)[4]) const {
    const Vec2f st = opt_.mapping.map(uv);
    // pbrt-v4 flips t so that v = 0 is the bottom row of the image.
    const float s = st.x, t = 1 - st.y;
    if (!opt_.bilinear) {
        xs[0] = int(std::floor(s * float(w_)));
        ys[0] = int(std::floor(t * float(h_)));
        ws[0] = 1;
        return 1;
    }
    const float x = s * float(w_) - 0.5f, y = t * float(h_) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const float dx = x - fx, dy = y - fy;
    const int x0 = int(fx), y0 = int(fy);
    const int ox[4] = {0, 1, 0, 1}, oy[4] = {0, 0, 1, 1};
    const float w[4] = {(1 - dx) * (1 - dy), dx * (1 - dy), (1 - dx) * dy, dx * dy};
    for (int i = 0; i < 4; ++i) {
        xs[i] = x0 + ox[i];
        ys[i] = y0 + oy[i];
        ws[i] = w[i];
    }
    return 4;
}

SampledSpectrum ImageSpectrumTexture::eval(const SurfacePoint& sp,
                                           const SampledWavelengths& wl) const {
    // pbrt-v4: the filtered RGB becomes a spectrum in the image's colour space (sRGB: Tessera
    // reads no chromaticities), clamped to [0, 1] for albedo, ≥ 0 for unbounded spectra.
    const Vec3f c = rgb(sp.uv);
    const RgbColorSpace& cs = RgbColorSpace::srgb();
    if (opt_.unbounded)
        return sample_rgb_unbounded(cs, {std::max(c.x, 0.0f), std::max(c.y, 0.0f),
                                         std::max(c.z, 0.0f)}, wl);
    return sample_rgb_albedo(cs, {std::clamp(c.x, 0.0f, 1.0f), std::clamp(c.y, 0.0f, 1.0f),
                                  std::clamp(c.z, 0.0f, 1.0f)}, wl);
}

Vec3f ImageSpectrumTexture::rgb(const Vec2f& uv) const {
    int xs[4], ys[4];
    float ws[4];
    const int n = footprint(uv, xs, ys, ws);
    Vec3f r{0, 0, 0};
    for (int i = 0; i < n; ++i) {
        if (ws[i] == 0 || !wrap(xs[i], ys[i])) continue;
        const float* p = &rgb_[3 * (size_t(ys[i]) * size_t(w_) + size_t(xs[i]))];
        r += Vec3f{p[0], p[1], p[2]} * ws[i];
    }
    return r;
}

}  // namespace tessera
