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

}  // namespace

float checkerboard_weight(float s, float t, float ds, float dt) {
    // pbrt-v4's Checkerboard(): d is the integral of the 1D ±1 check function (scaled), bf its
    // box-filtered value; the 2D weight of tex2 is 0.5 − bf(s)·bf(t)/2.
    const auto d = [](float x) {
        const float y = x / 2 - std::floor(x / 2) - 0.5f;
        return x / 2 + y * (1 - 2 * std::abs(y));
    };
    const auto bf = [&](float x, float r) -> float {
        if (std::floor(x - r) == std::floor(x + r)) return 1 - 2 * float(std::int64_t(std::floor(x)) & 1);
        return (d(x + r) - 2 * d(x) + d(x - r)) / (r * r);
    };
    return 0.5f - bf(s, 1.5f * ds) * bf(t, 1.5f * dt) / 2;
}

SampledSpectrum CheckerboardTexture::eval(const SurfacePoint& sp,
                                          const SampledWavelengths& wl) const {
    const Vec2f st = map_.map(sp.uv);
    const float ds = std::max(std::abs(map_.su * sp.dudx), std::abs(map_.su * sp.dudy));
    const float dt = std::max(std::abs(map_.sv * sp.dvdx), std::abs(map_.sv * sp.dvdy));
    const float w = checkerboard_weight(st.x, st.y, ds, dt);
    if (w == 0) return tex1_->eval(sp, wl);
    if (w == 1) return tex2_->eval(sp, wl);
    return tex1_->eval(sp, wl) * (1 - w) + tex2_->eval(sp, wl) * w;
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

float ColorEncoding::quantize8(float v) const { return decode8(code8(v)); }

Decode8Table::Decode8Table(const ColorEncoding& e) : enc_(e) {
    for (int k = 0; k < 256; ++k) {
        inputs_[size_t(k)] = float(k) / 255;
        decoded_[size_t(k)] = e.decode8(float(k));
    }
}

float ColorEncoding::code8(float v) const {
    float code = 0;  // pbrt-v4's uint8 code, as a float
    switch (kind) {
        case Kind::kSrgb:
            if (v <= 0) code = 0;
            else if (v >= 1) code = 255;
            else {
                const float e = v <= 0.0031308f ? 12.92f * v
                                                : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
                code = std::clamp(std::round(255 * e), 0.0f, 255.0f);
            }
            break;
        case Kind::kLinear:
            code = std::floor(std::clamp(v * 255 + 0.5f, 0.0f, 255.0f));
            break;
        case Kind::kGamma: {
            const int i = int(std::clamp(v * 1023, 0.0f, 1023.0f));
            code = std::floor(std::clamp(255 * std::pow(float(i) / 1023, 1 / gamma) + 0.5f, 0.0f, 255.0f));
            break;
        }
    }
    return code;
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
    img.encoding = encoding;
    img.eight_bit = decode;
    for (size_t i = 0; i < px.size() && img.eight_bit; ++i) {
        const float c = px[i] * 255;
        if (i % size_t(nc) < used && std::abs(c - std::round(c)) > 1e-3f) img.eight_bit = false;
    }
    img.rgb.resize(size_t(img.width) * size_t(img.height) * 3);
    const Decode8Table table(encoding);
    for (size_t i = 0; i < size_t(img.width) * size_t(img.height); ++i) {
        const float* p = &px[i * size_t(nc)];
        for (int c = 0; c < 3; ++c) {
            const float v = nc >= 3 ? p[c] : p[0];
            img.rgb[3 * i + size_t(c)] = decode ? table.to_linear(v) : v;
        }
    }
    return img;
}

ImageSpectrumTexture::ImageSpectrumTexture(const RgbImage& image, const ImageTextureOptions& opt)
    : w_(image.width), h_(image.height), opt_(opt),
      mip_(image.width, image.height, image.rgb, opt.wrap, opt.pyramid,
           image.eight_bit ? std::function<float(float)>([table = Decode8Table(image.encoding)](
                                                              float v) { return table.quantize8(v); })
                           : std::function<float(float)>()) {}

Vec3f ImageSpectrumTexture::finish(const Vec3f& f) const {
    Vec3f v = f * opt_.scale;
    if (opt_.invert) v = Vec3f{1, 1, 1} - v;
    return {std::max(v.x, 0.0f), std::max(v.y, 0.0f), std::max(v.z, 0.0f)};
}

Vec3f ImageSpectrumTexture::filtered_rgb(const SurfacePoint& sp) const {
    const UVMapping& m = opt_.mapping;
    const Vec2f st = m.map(sp.uv);
    // pbrt-v4 flips t so that v = 0 is the image's bottom row; the derivatives keep their
    // sign, as pbrt-v4's (dsdx, dtdx), (dsdy, dtdy).
    return finish(mip_.filter(opt_.filter, opt_.max_anisotropy, st.x, 1 - st.y, m.su * sp.dudx,
                              m.sv * sp.dvdx, m.su * sp.dudy, m.sv * sp.dvdy));
}

Vec3f ImageSpectrumTexture::rgb(const Vec2f& uv) const {
    const Vec2f st = opt_.mapping.map(uv);
    return finish(mip_.bilerp(0, st.x, 1 - st.y));
}

SampledSpectrum ImageSpectrumTexture::eval(const SurfacePoint& sp,
                                           const SampledWavelengths& wl) const {
    // pbrt-v4: the value becomes a spectrum in the image's colour space (sRGB: Tessera reads
    // no chromaticities), clamped to [0, 1] for albedo, ≥ 0 (already) for unbounded spectra.
    const Vec3f c = filtered_rgb(sp);
    const RgbColorSpace& cs = RgbColorSpace::srgb();
    if (opt_.unbounded) return sample_rgb_unbounded(cs, c, wl);
    return sample_rgb_albedo(cs, {std::min(c.x, 1.0f), std::min(c.y, 1.0f), std::min(c.z, 1.0f)},
                             wl);
}

}  // namespace tessera
