// Procedural and image textures behind SpectrumTexture: pbrt-v4's uv mapping, "checkerboard"
// (2D) and "imagemap" (OpenImageIO files, bilinear lookups, RGB texels as sigmoid spectra).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "materials/mipmap.h"
#include "materials/texture.h"

namespace tessera {

/// pbrt-v4's UVMapping: (s, t) = (su·u + du, sv·v + dv).
struct UVMapping {
    float su = 1, sv = 1, du = 0, dv = 0;
    Vec2f map(const Vec2f& uv) const { return {su * uv.x + du, sv * uv.y + dv}; }
};

/// 2D checkerboard: tex1 where ⌊s⌋ + ⌊t⌋ is even, tex2 where odd, filtered over the hit's
/// footprint as pbrt-v4's Checkerboard(): with half-widths ds = 1.5·max(|∂s/∂x|, |∂s/∂y|) and dt
/// likewise, the closed-form integral of the checks against a triangle filter gives the weight
/// w of tex2, (1 − w)·tex1 + w·tex2 (a texture of weight 0 is not evaluated). At zero footprint
/// (no differentials) it is the point-sampled parity.
class CheckerboardTexture final : public SpectrumTexture {
  public:
    CheckerboardTexture(UVMapping mapping, SpectrumTexturePtr tex1, SpectrumTexturePtr tex2)
        : map_(mapping), tex1_(std::move(tex1)), tex2_(std::move(tex2)) {}
    SampledSpectrum eval(const SurfacePoint& sp, const SampledWavelengths& wl) const override;

  private:
    UVMapping map_;
    SpectrumTexturePtr tex1_, tex2_;
};

/// pbrt-v4 "scale": tex · scale, per wavelength (a float texture is a grey spectrum texture, so
/// either may be one).
class ScaleTexture final : public SpectrumTexture {
  public:
    ScaleTexture(SpectrumTexturePtr tex, SpectrumTexturePtr scale)
        : tex_(std::move(tex)), scale_(std::move(scale)) {}
    SampledSpectrum eval(const SurfacePoint& sp, const SampledWavelengths& wl) const override {
        return tex_->eval(sp, wl) * scale_->eval(sp, wl);
    }

  private:
    SpectrumTexturePtr tex_, scale_;
};

/// pbrt-v4 "mix": (1 − amount) · tex1 + amount · tex2, amount a (grey) float texture.
class MixTexture final : public SpectrumTexture {
  public:
    MixTexture(SpectrumTexturePtr tex1, SpectrumTexturePtr tex2, SpectrumTexturePtr amount)
        : tex1_(std::move(tex1)), tex2_(std::move(tex2)), amount_(std::move(amount)) {}
    SampledSpectrum eval(const SurfacePoint& sp, const SampledWavelengths& wl) const override;

  private:
    SpectrumTexturePtr tex1_, tex2_, amount_;
};

/// pbrt-v4 "bilerp": bilinear in the mapped (s, t) between v00 (0,0), v10 (1,0), v01 (0,1) and
/// v11 (1,1); outside [0,1]² it extrapolates, as pbrt's does.
class BilerpTexture final : public SpectrumTexture {
  public:
    BilerpTexture(UVMapping mapping, SpectrumTexturePtr v00, SpectrumTexturePtr v01,
                  SpectrumTexturePtr v10, SpectrumTexturePtr v11)
        : map_(mapping), v00_(std::move(v00)), v01_(std::move(v01)), v10_(std::move(v10)),
          v11_(std::move(v11)) {}
    SampledSpectrum eval(const SurfacePoint& sp, const SampledWavelengths& wl) const override;

  private:
    UVMapping map_;
    SpectrumTexturePtr v00_, v01_, v10_, v11_;
};

/// pbrt-v4's Checkerboard() weight of tex2 at (s, t) with footprint half-widths (ds, dt) before
/// the 1.5 factor, i.e. ds = max(|∂s/∂x|, |∂s/∂y|).
float checkerboard_weight(float s, float t, float ds, float dt);

/// How integer pixel values decode to linear: "sRGB", "linear" or "gamma G" (pbrt-v4's names).
struct ColorEncoding {
    enum class Kind { kLinear, kSrgb, kGamma } kind = Kind::kSrgb;
    float gamma = 1;
    /// nullopt when s is not one of the forms above.
    static std::optional<ColorEncoding> parse(const std::string& s);
    /// v ∈ [0, 1] (the code value / max code) → linear.
    float to_linear(float v) const;
    /// A linear value stored as an 8-bit code the way pbrt-v4's encodings store it
    /// (ColorEncoding::FromLinear: sRGB rounds the encoded value, linear rounds v·255, gamma
    /// goes through a 1024-entry inverse table), then decoded again.
    float quantize8(float linear) const;
    /// The code (0…255, as a float) quantize8 stores; quantize8(v) = decode8(code8(v)).
    float code8(float linear) const;
    /// to_linear(code / 255) of a code 0…255 (as a float), as quantize8 decodes it.
    float decode8(float code) const { return to_linear(code / 255); }
};

/// ColorEncoding::quantize8 and to_linear of 8-bit inputs with the 256 decoded values computed
/// once (a texture's load decodes every texel of every MIP level; each is a powf): the same
/// floats as the encoding's own functions, only faster.
class Decode8Table {
public:
    explicit Decode8Table(const ColorEncoding& e);
    /// e.quantize8(v): the encoding's code, decoded from the table.
    float quantize8(float v) const { return decoded_[size_t(enc_.code8(v))]; }
    /// e.to_linear(v): from the table when v is exactly the float code / 255 of a code.
    float to_linear(float v) const {
        const long k = std::lround(v * 255);
        return k >= 0 && k <= 255 && inputs_[size_t(k)] == v ? decoded_[size_t(k)] : enc_.to_linear(v);
    }

private:
    ColorEncoding enc_;
    std::array<float, 256> inputs_{}, decoded_{};
};

/// Linear RGB texels, row-major, row 0 = the top row of the file.
struct RgbImage {
    int width = 0, height = 0;
    std::vector<float> rgb;  ///< 3 floats per texel
    /// The file holds 8-bit codes (read_rgb_image: every value a multiple of 1/255) decoded
    /// with `encoding`: pbrt-v4 then stores every MIP level as 8-bit codes again.
    bool eight_bit = false;
    ColorEncoding encoding;
    Vec3f texel(int x, int y) const {
        const float* p = &rgb[3 * (size_t(y) * size_t(width) + size_t(x))];
        return {p[0], p[1], p[2]};
    }
};

/// Reads any file OpenImageIO knows. Integer formats (8/16-bit) are decoded with `encoding`
/// (eight_bit set when every code read is a multiple of 1/255: 8-bit files, or 16-bit files of
/// 8-bit data, whose levels pbrt-v4 keeps as half floats, a difference below 0.05 %);
/// floating-point formats are taken as linear. One channel (or grey + alpha) becomes grey;
/// otherwise the first three channels are R, G, B (alpha ignored). Throws std::runtime_error
/// naming the file when it cannot be read.
RgbImage read_rgb_image(const std::string& path, const ColorEncoding& encoding);

struct ImageTextureOptions {
    UVMapping mapping;
    WrapMode wrap = WrapMode::kRepeat;
    MipFilter filter = MipFilter::kBilinear;  ///< pbrt-v4's "filter" (its default: bilinear)
    float max_anisotropy = 8;                 ///< pbrt-v4's "maxanisotropy" (EWA only)
    /// false: no pyramid, lookups bilinear at full resolution whatever the footprint (normal
    /// maps, which pbrt-v4 reads with Image::Bilerp).
    bool pyramid = true;
    float scale = 1;         ///< multiplies the filtered RGB, before invert
    bool invert = false;     ///< rgb → 1 − rgb (then clamped at 0, as pbrt-v4)
    bool unbounded = false;  ///< RGBUnboundedSpectrum (e.g. eta) instead of clamped albedo
};

/// pbrt-v4 "imagemap" with spectral texels, looked up in pbrt-v4's MIP pyramid (mipmap.h) at
/// (s, 1 − t), so uv (0, 0) is the image's bottom-left corner, with the footprint
/// (su·∂u/∂x, sv·∂v/∂x), (su·∂u/∂y, sv·∂v/∂y) of the surface point's uv derivatives (zero
/// without ray differentials: full resolution). Value: ClampZero(invert ? 1 − scale·f : scale·f)
/// for the filtered RGB f, as pbrt-v4's SpectrumImageTexture::Evaluate.
///
/// RGB → spectrum as pbrt-v4: the value goes through the sRGB RGB → spectrum table (the
/// image's colour space; Tessera reads no chromaticities), as RGBAlbedoSpectrum of the value
/// clamped to [0, 1], or RGBUnboundedSpectrum (≥ 0) when `unbounded`. One table lookup per
/// evaluation; nothing is precomputed per texel.
class ImageSpectrumTexture final : public SpectrumTexture {
  public:
    ImageSpectrumTexture(const RgbImage& image, const ImageTextureOptions& options);
    /// Filtered spectral value at sp (uv and its derivatives); thread-safe.
    SampledSpectrum eval(const SurfacePoint& sp, const SampledWavelengths& wl) const override;
    /// The filtered RGB value at sp after scale, invert and the clamp at 0.
    Vec3f filtered_rgb(const SurfacePoint& sp) const;
    /// Full-resolution bilinear RGB at uv after scale, invert and the clamp at 0 (normal maps).
    Vec3f rgb(const Vec2f& uv) const;
    int width() const { return w_; }
    int height() const { return h_; }
    const RgbMipMap& mipmap() const { return mip_; }

  private:
    Vec3f finish(const Vec3f& filtered) const;

    int w_ = 0, h_ = 0;
    ImageTextureOptions opt_;
    RgbMipMap mip_;
};

}  // namespace tessera
