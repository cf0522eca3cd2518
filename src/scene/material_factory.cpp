// Material and texture factory for pbrt-v4 scenes. This block is the user manual.
//
// Common to "dielectric", "conductor" and the coatings (microfacet roughness, Trowbridge–Reitz/GGX;
// the coated materials prefix the names, e.g. "interface.roughness"):
//   float|texture roughness   0     isotropic roughness; used for whichever of u/v is absent
//   float|texture uroughness  (roughness)  roughness along the surface's first tangent (∂p/∂u)
//   float|texture vroughness  (roughness)  roughness along the second tangent
//   bool  remaproughness      true  α = √roughness (pbrt-v4); false: α = roughness
//   α < 0.001 (both axes) is a perfectly smooth surface (delta lobes, no light sampling).
//   "texture" names a float texture (pbrt-v4's float namespace), evaluated at every hit and
//   remapped there: the surface is smooth (a mirror / clear glass) where α < 0.001 and rough
//   elsewhere; negative texture values count as 0. Light sampling stays on for a textured
//   roughness (it is not smooth everywhere; at its smooth points f = 0). Values must be ≥ 0.
//
// Every material but "mix" (pbrt-v4) — bump and normal mapping (materials/bump.h):
//   float|texture displacement  none  height d along the normal (a float texture, or a
//                               constant): the shading normal becomes that of the displaced
//                               surface, ∂p/∂u + ∂d/∂u·n + d·∂n/∂u (and the same in v), ∂d/∂u
//                               by a finite difference over pbrt-v4's step ½(|∂u/∂x| + |∂u/∂y|)
//                               of the hit's ray-differential footprint (0.0005 where that is
//                               0), and the same in v. A constant d keeps the d·∂n/∂u
//                               term (it bends normals on curved surfaces), as pbrt-v4.
//   string normalmap  ""        an image of tangent-space normals 2·rgb − 1 in the frame
//                               (∂p/∂u, n × ∂p/∂u, n), read linearly (8-bit: code/255),
//                               repeat-wrapped, bilinear, uv (0, 0) at its bottom-left;
//                               relative to the scene file that names it. Wins over
//                               displacement when both are given (pbrt-v4).
//
// Material "hair" (pbrt-v4's HairBxDF: d'Eon et al. 2011, Chiang et al. 2016; materials/hair.h).
// Meant for curves, whose uv.y gives the offset h = 2v − 1 across the fibre; on other shapes h
// follows their v. Absorption from the first of these that is given (pbrt-v4's precedence; the
// later ones are then read and ignored, as pbrt-v4 warns and ignores them):
//   spectrum|rgb|texture sigma_a   none  σ_a per unit fibre radius (unbounded; < 0 counts as 0)
//   spectrum|rgb|texture reflectance  none  the hair's colour; σ_a by Chiang et al.'s inversion
//                                   (depends on beta_n), per wavelength
//   float|texture eumelanin   1.3 when neither melanin is given   concentrations: σ_a =
//   float|texture pheomelanin 0     eu·(0.419, 0.697, 1.37) + pheo·(0.187, 0.4, 1.05) as sRGB
//                                   (unbounded RGB spectrum)
//   float|texture eta      1.55  IOR of the fibre
//   float|texture beta_m   0.3   longitudinal roughness, [0, 1]
//   float|texture beta_n   0.3   azimuthal roughness, [0, 1]
//   float|texture alpha    2     scale tilt in degrees
//   Values outside [0, 1] for beta_m/beta_n and eta ≤ 0 are errors; textures are clamped.
//
// Material "diffuse" (Lambertian):
//   spectrum|rgb|texture reflectance  0.5   clamped to [0, 1] per wavelength
//
// Material "dielectric" (glass-like interface; the shading normal points outside):
//   float|spectrum|rgb eta  1.5   IOR inside / outside. A spectrum that is not constant (e.g.
//                                 "glass-BK7", or an inline [λ η ...] list) disperses: the path
//                                 keeps only its hero wavelength from then on (pbrt-v4).
//   roughness parameters as above; smooth: Fresnel-chosen specular reflection/refraction;
//   rough: pbrt-v4's rough dielectric (reflection + transmission through the generalised half
//   vector). Transmitted radiance is divided by η² (camera paths carry radiance).
//   Tessera extension — absorption inside the volume (Beer–Lambert, applied by the integrator
//   as exp(−σ·d) for every length d travelled inside; pbrt-v4 would need a medium):
//   spectrum|rgb absorption            none  σ_a per scene unit of length (rgb: unbounded)
//   spectrum|rgb transmittancecolor    none  colour c seen through a thickness d:
//   float transmittancedistance        1     σ = −ln(c)/d (c clamped to ≥ 1e-6; rgb in [0, 1])
//   Giving both absorption and transmittancecolor is an error.
//
// Material "conductor" (metal; both sides reflect):
//   spectrum|rgb|float|texture eta     metal-Cu-eta   real part η of the complex IOR
//   spectrum|rgb|float|texture k       metal-Cu-k     imaginary part κ
//   spectrum|rgb|texture reflectance   none           instead of eta/k: η = 1,
//                                      κ = 2√r/√(1 − r), r clamped to [0, 0.9999] (pbrt-v4);
//                                      giving it together with eta or k is an error
//   roughness parameters as above; smooth = mirror.
//
// Layered materials (pbrt-v4's LayeredBxDF, two-sided: a dielectric coating over an opaque base,
// evaluated by a stochastic random walk; f and pdf are unbiased estimates, deterministic per
// direction pair). Common parameters:
//   float|texture thickness  0.01  slab thickness (≥ 0), in units where the slab's extinction
//                                  is 1
//   spectrum|rgb|texture albedo  0   single-scattering albedo of the slab, clamped to [0, 1]
//                                    (0: an absorbing slab of transmittance exp(−thickness/|cos|))
//   float|texture g          0     Henyey–Greenstein asymmetry of the slab's medium, clamped to
//                                  [−1, 1]
//   integer maxdepth   10    scattering events per walk (≥ 1)
//   integer nsamples   1     walks averaged per evaluation (≥ 1)
//   thickness and g may name float textures (evaluated per hit; thickness < 0 counts as 0, g is
//   clamped to [−1, 1]).
//
// Material "coateddiffuse" (Lambertian base under the coating):
//   spectrum|rgb|texture reflectance  0.5  base reflectance, clamped to [0, 1]
//   roughness, uroughness, vroughness (float|texture), remaproughness: the coating, as above
//   float|spectrum eta  1.5   coating IOR; 0 means 1; a non-constant spectrum keeps only the
//                             path's hero wavelength (pbrt-v4)
//
// Material "coatedconductor" (conductor base under the coating):
//   interface.roughness, interface.uroughness, interface.vroughness  0   the coating
//                                                  (float|texture each, as above)
//   float|spectrum interface.eta   1.5   coating IOR (0 means 1; non-constant: hero only)
//   spectrum|rgb|float|texture conductor.eta  metal-Cu-eta   base IOR η (relative to vacuum;
//   spectrum|rgb|float|texture conductor.k    metal-Cu-k     the walk divides η, κ by the
//                                                            coating's IOR, as pbrt-v4)
//   spectrum|rgb|texture reflectance  none  instead of conductor.eta/k (as "conductor")
//   conductor.roughness, conductor.uroughness, conductor.vroughness  0   the base
//                                                  (float|texture each)
//   bool remaproughness  true  applies to both
//
// Material "thindielectric" (a thin glass sheet: no refraction, interreflection inside):
//   float|spectrum eta  1.5   (0 means 1); a non-constant spectrum terminates secondaries
//   smooth only: R' = R + T²R/(1 − R²), T' = 1 − R'; reflection or straight-through transmission
//
// Material "diffusetransmission" (Lambertian reflection and transmission, e.g. leaves, paper):
//   spectrum|rgb|texture reflectance 0.25, transmittance 0.25; float scale 1 (×both, then
//   clamped to [0, 1]); the lobe is chosen with probability max(R)/(max(R) + max(T))
//
// Material "mix":
//   string materials [a b]   two MakeNamedMaterial names (resolved by the scene builder)
//   float|texture amount 0.5 b is used with probability amount: one material per intersection,
//                             chosen from a hash of (p, wo) (pbrt-v4 also hashes the material
//                             pointers, which would change from run to run). A mix's materials
//                             do not tint by absorption (absorbs() is false).
//
// Material "interface" (no parameters): marks a boundary between participating media; rays pass
//   through it unchanged and it is no scattering vertex (pbrt-v4: a null BSDF).
//
// Not supported (SceneError at the directive): every other type.
//
// Texture "name" "spectrum"|"float" <class> — common parameters (pbrt-v4's uv mapping):
//   string mapping  "uv"   only "uv" is supported
//   float uscale 1, vscale 1, udelta 0, vdelta 0:  (s, t) = (uscale·u + udelta, vscale·v + vdelta)
// Values are spectrum|rgb (spectrum textures) or float (float textures → grey spectra).
//   "constant":      value 1
//   "checkerboard":  integer dimension 2 (3 is unsupported); tex1 1, tex2 0 (values or
//                    "texture" names): tex1 where ⌊s⌋ + ⌊t⌋ is even, filtered over the hit's
//                    ray-differential footprint as pbrt-v4 (textures.h).
//   "imagemap":      string filename (required; relative to the directory of the scene file
//                    that holds it; any format OpenImageIO reads)
//                    string encoding "sRGB" | "linear" | "gamma G": decodes 8/16-bit files
//                                    (default sRGB); float files (EXR, HDR) are linear
//                    string wrap "repeat" | "clamp" | "black"
//                    string filter "bilinear" | "point" | "trilinear" | "ewa": pbrt-v4's MIP
//                                  filters over the ray-differential footprint (mipmap.h)
//                    float maxanisotropy 8 (EWA's bound on the ellipse's eccentricity, ≥ 1)
//                    float scale 1; bool invert false (rgb → max(0, 1 − scale·rgb))
//                    uv (0, 0) is the image's bottom-left corner (pbrt-v4 flips t). RGB texels
//                    become sigmoid spectra through a quantised palette: see textures.h.
//   "scale":         tex 1 (value or texture of the same kind) × scale 1 (float value or float
//                    texture name)
//   "mix":           (1 − amount)·tex1 + amount·tex2; tex1 0, tex2 1; amount 0.5 (float value or
//                    float texture name)
//   "bilerp":        bilinear in (s, t): v00 0, v01 1, v10 0, v11 1 (values or texture names)
// "texture" parameters name a texture of the parameter's kind: float textures for float
// parameters (scale, amount; tex1/tex2/value of a float texture), spectrum textures otherwise —
// pbrt-v4's two namespaces. Not supported: "directionmix", "dots", "fbm", "wrinkled", "windy",
// "marble", "ptex" and 3D checkerboards (SceneError naming the class).
#include "scene/material_factory.h"

#include <cmath>
#include <filesystem>

#include "materials/bump.h"
#include "materials/conductor.h"
#include "materials/dielectric.h"
#include "materials/diffuse.h"
#include "materials/hair.h"
#include "materials/diffuse_transmission.h"
#include "materials/layered.h"
#include "materials/mix.h"
#include "materials/textures.h"
#include "materials/thin_dielectric.h"
#include "media/interface_material.h"

namespace tessera {

namespace {

std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + ("\"" + v[i] + "\"");
    return s;
}

SpectrumTexturePtr constant_texture(SpectrumPtr s) {
    return std::make_shared<ConstantSpectrumTexture>(std::move(s));
}

/// A "texture" parameter resolved through the lookup, in the namespace of `kind`.
SpectrumTexturePtr lookup_texture(const ParamDict& p, const std::string& name,
                                  const TextureLookup& textures,
                                  TextureKind kind = TextureKind::kSpectrum) {
    const Param& param = *p.find(name);
    const std::string tex = p.get_texture(name);
    if (!textures) p.fail(param, "texture references are not available here");
    SpectrumTexturePtr t;
    try {
        t = textures(tex, param.loc, kind);
    } catch (const SceneError& e) {
        // The lookup's own "no such texture" error (at the parameter): name the parameter too.
        // Errors from building the texture carry the texture's locations and pass unchanged.
        const FileLoc& l = e.loc();
        if (l.file != param.loc.file || l.line != param.loc.line || l.column != param.loc.column)
            throw;
        p.fail(param, e.message());
    }
    if (!t)
        p.fail(param, std::string("no ") + (kind == TextureKind::kFloat ? "float" : "spectrum") +
                          " texture named \"" + tex + "\"");
    return t;
}

/// spectrum | rgb | float | texture parameter as a texture; nullptr when absent and def is null.
SpectrumTexturePtr spectrum_texture_param(const ParamDict& p, const std::string& name,
                                          SpectrumType type, SpectrumPtr def,
                                          const TextureLookup& textures) {
    const std::string t = p.type_of(name);
    if (t == "texture") return lookup_texture(p, name, textures);
    if (t == "float")
        return constant_texture(std::make_shared<ConstantSpectrum>(p.get_float(name, 0)));
    SpectrumPtr s = p.get_spectrum(name, type, std::move(def));
    return s ? constant_texture(std::move(s)) : nullptr;
}

/// A float parameter that may name a float texture (pbrt-v4's FloatTexture parameters).
struct FloatOrTexture {
    float value = 0;
    SpectrumTexturePtr texture;  ///< set ⇔ "texture": the float texture it names

    SpectrumTexturePtr as_texture() const {
        return texture ? texture : constant_texture(std::make_shared<ConstantSpectrum>(value));
    }
};

/// The float texture `name` names, or its value (def when absent) checked by `ok`.
FloatOrTexture float_or_texture(const ParamDict& p, const std::string& name, float def,
                                bool (*ok)(float), const char* requirement,
                                const TextureLookup& textures) {
    if (p.type_of(name) == "texture")
        return {0, lookup_texture(p, name, textures, TextureKind::kFloat)};
    const float v = p.get_float(name, def);
    if (!ok(v)) p.fail(*p.find(name), requirement);
    return {v, nullptr};
}

FloatOrTexture roughness_param(const ParamDict& p, const std::string& name,
                               const TextureLookup& textures) {
    return float_or_texture(
        p, name, 0.0f, [](float r) { return r >= 0; }, "roughness must be ≥ 0", textures);
}

/// Roughness parameters named prefix + "roughness" / "uroughness" / "vroughness": a constant
/// distribution when all are values (α computed here, once), else per-hit textures.
SurfaceRoughness distribution_params(const ParamDict& p, const TextureLookup& textures,
                                     const std::string& prefix = "") {
    const std::string u = prefix + "uroughness", v = prefix + "vroughness";
    const bool has_u = p.has(u), has_v = p.has(v);
    const FloatOrTexture rough =
        (has_u && has_v) ? FloatOrTexture{} : roughness_param(p, prefix + "roughness", textures);
    const FloatOrTexture ur = has_u ? roughness_param(p, u, textures) : rough;
    const FloatOrTexture vr = has_v ? roughness_param(p, v, textures) : rough;
    const bool remap = p.get_bool("remaproughness", true);
    if (ur.texture || vr.texture) {
        // One texture for both axes (isotropic "roughness") stays one, evaluated once per hit.
        SpectrumTexturePtr ut = ur.as_texture();
        SpectrumTexturePtr vt = vr.texture == ur.texture ? ut : vr.as_texture();
        return SurfaceRoughness(std::move(ut), std::move(vt), remap);
    }
    if (remap)
        return TrowbridgeReitz{TrowbridgeReitz::roughness_to_alpha(ur.value),
                               TrowbridgeReitz::roughness_to_alpha(vr.value)};
    return TrowbridgeReitz{ur.value, vr.value};
}

/// σ(λ) = −ln(c(λ)) / d: the absorption that leaves transmittance c after distance d.
class TransmittanceAbsorption final : public Spectrum {
  public:
    TransmittanceAbsorption(SpectrumPtr c, float d) : c_(std::move(c)), d_(d) {}
    float eval(float lambda) const override {
        return -std::log(std::clamp(c_->eval(lambda), 1e-6f, 1.0f)) / d_;
    }
    float max_value() const override { return -std::log(1e-6f) / d_; }
    bool is_constant() const override { return c_->is_constant(); }

  private:
    SpectrumPtr c_;
    float d_;
};

MaterialPtr make_diffuse(const ParamDict& p, const TextureLookup& textures) {
    return std::make_shared<DiffuseMaterial>(
        spectrum_texture_param(p, "reflectance", SpectrumType::kAlbedo,
                               std::make_shared<ConstantSpectrum>(0.5f), textures));
}

MaterialPtr make_dielectric(const ParamDict& p, const TextureLookup& textures) {
    SpectrumPtr eta;
    const std::string et = p.type_of("eta");
    if (et == "float") {
        const float e = p.get_float("eta", 1.5f);
        if (!(e > 0)) p.fail(*p.find("eta"), "eta must be > 0");
        eta = std::make_shared<ConstantSpectrum>(e);
    } else if (et == "texture") {
        p.fail(*p.find("eta"), "eta must be a value (float or spectrum), not a texture");
    } else {
        eta = p.get_spectrum("eta", SpectrumType::kUnbounded,
                             std::make_shared<ConstantSpectrum>(1.5f));
    }
    SpectrumPtr sigma = p.get_spectrum("absorption", SpectrumType::kUnbounded, nullptr);
    SpectrumPtr tc = p.get_spectrum("transmittancecolor", SpectrumType::kAlbedo, nullptr);
    const float td = p.get_float("transmittancedistance", 1.0f);
    if (sigma && tc)
        p.fail(*p.find("transmittancecolor"),
               "give either \"absorption\" or "
               "\"transmittancecolor\", not both");
    if (p.has("transmittancedistance") && !(td > 0))
        p.fail(*p.find("transmittancedistance"), "must be > 0");
    if (p.has("transmittancedistance") && !tc)
        p.fail(*p.find("transmittancedistance"), "needs \"transmittancecolor\"");
    if (tc) sigma = std::make_shared<TransmittanceAbsorption>(tc, td);
    return std::make_shared<DielectricMaterial>(eta, distribution_params(p, textures), sigma);
}

/// The conductor from its eta/k (names prefixed) or "reflectance" parameters.
std::shared_ptr<const ConductorMaterial> conductor_params(const ParamDict& p,
                                                          const TextureLookup& textures,
                                                          const std::string& prefix,
                                                          const SurfaceRoughness& distrib) {
    const std::string eta_name = prefix + "eta", k_name = prefix + "k";
    if (p.has("reflectance")) {
        if (p.has(eta_name) || p.has(k_name))
            p.fail(*p.find("reflectance"), "give either \"reflectance\" or \"" + eta_name +
                                               "\"/\"" + k_name + "\", not both");
        return ConductorMaterial::from_reflectance(
            spectrum_texture_param(p, "reflectance", SpectrumType::kAlbedo, nullptr, textures),
            distrib);
    }
    auto eta = spectrum_texture_param(p, eta_name, SpectrumType::kUnbounded,
                                      named_spectrum("metal-Cu-eta"), textures);
    auto k = spectrum_texture_param(p, k_name, SpectrumType::kUnbounded,
                                    named_spectrum("metal-Cu-k"), textures);
    return std::make_shared<ConductorMaterial>(eta, k, distrib);
}

MaterialPtr make_conductor(const ParamDict& p, const TextureLookup& textures) {
    return conductor_params(p, textures, "", distribution_params(p, textures));
}

/// The coating's IOR: a float or a spectrum (pbrt-v4: 0 means 1, handled by the material).
SpectrumPtr coating_eta(const ParamDict& p, const std::string& name) {
    const std::string t = p.type_of(name);
    if (t == "texture") p.fail(*p.find(name), "must be a value (float or spectrum), not a texture");
    if (t == "float") {
        const float e = p.get_float(name, 1.5f);
        if (!(e >= 0)) p.fail(*p.find(name), "must be ≥ 0");
        return std::make_shared<ConstantSpectrum>(e);
    }
    return p.get_spectrum(name, SpectrumType::kUnbounded, std::make_shared<ConstantSpectrum>(1.5f));
}

LayerSettings layer_params(const ParamDict& p, const TextureLookup& textures) {
    LayerSettings l;
    const FloatOrTexture thickness = float_or_texture(
        p, "thickness", 0.01f, [](float v) { return v >= 0 && std::isfinite(v); }, "must be ≥ 0",
        textures);
    const FloatOrTexture g = float_or_texture(
        p, "g", 0.0f, [](float v) { return std::isfinite(v); }, "must be a finite number",
        textures);
    l.thickness = thickness.value;
    l.thickness_texture = thickness.texture;
    l.g = g.value;
    l.g_texture = g.texture;
    l.albedo = spectrum_texture_param(p, "albedo", SpectrumType::kAlbedo, nullptr, textures);
    l.max_depth = p.get_int("maxdepth", 10);
    if (l.max_depth < 1) p.fail(*p.find("maxdepth"), "must be ≥ 1");
    l.nsamples = p.get_int("nsamples", 1);
    if (l.nsamples < 1) p.fail(*p.find("nsamples"), "must be ≥ 1");
    return l;
}

MaterialPtr make_coated_diffuse(const ParamDict& p, const TextureLookup& textures) {
    auto r = spectrum_texture_param(p, "reflectance", SpectrumType::kAlbedo,
                                    std::make_shared<ConstantSpectrum>(0.5f), textures);
    SurfaceRoughness coat = distribution_params(p, textures);
    SpectrumPtr eta = coating_eta(p, "eta");
    return std::make_shared<CoatedDiffuseMaterial>(std::move(r), std::move(coat), std::move(eta),
                                                   layer_params(p, textures));
}

MaterialPtr make_coated_conductor(const ParamDict& p, const TextureLookup& textures) {
    SurfaceRoughness coat = distribution_params(p, textures, "interface.");
    SpectrumPtr eta = coating_eta(p, "interface.eta");
    auto base = conductor_params(p, textures, "conductor.",
                                 distribution_params(p, textures, "conductor."));
    return std::make_shared<CoatedConductorMaterial>(std::move(base), std::move(coat),
                                                     std::move(eta), layer_params(p, textures));
}

// --- textures --------------------------------------------------------------------------------

UVMapping mapping_params(const TextureEntity& tex) {
    const ParamDict& p = tex.params;
    const std::string m = p.get_string("mapping", "uv");
    if (m != "uv")
        p.fail(*p.find("mapping"), "mapping \"" + m + "\" is not supported (only \"uv\")");
    return {p.get_float("uscale", 1), p.get_float("vscale", 1), p.get_float("udelta", 0),
            p.get_float("vdelta", 0)};
}

/// A texture's value parameter: float for float textures, else spectrum|rgb (or a nested
/// texture name).
SpectrumTexturePtr texture_value(const TextureEntity& tex, const std::string& name, float def,
                                 const TextureLookup& textures, SpectrumType type) {
    const ParamDict& p = tex.params;
    if (p.type_of(name) == "texture")
        return lookup_texture(p, name, textures,
                              tex.value_type == "float" ? TextureKind::kFloat : TextureKind::kSpectrum);
    if (tex.value_type == "float" || p.type_of(name) == "float")
        return constant_texture(std::make_shared<ConstantSpectrum>(p.get_float(name, def)));
    return constant_texture(p.get_spectrum(name, type, std::make_shared<ConstantSpectrum>(def)));
}

/// A float-texture parameter of a texture (pbrt's "scale", "amount"): a float value or the
/// name of a float texture.
SpectrumTexturePtr float_texture_value(const TextureEntity& tex, const std::string& name,
                                       float def, const TextureLookup& textures) {
    const ParamDict& p = tex.params;
    if (p.type_of(name) == "texture") return lookup_texture(p, name, textures, TextureKind::kFloat);
    return constant_texture(std::make_shared<ConstantSpectrum>(p.get_float(name, def)));
}

SpectrumTexturePtr make_imagemap(const TextureEntity& tex, SpectrumType type) {
    const ParamDict& p = tex.params;
    const std::string filename = p.get_string("filename", "");
    if (filename.empty())
        throw SceneError(
            tex.loc, "Texture \"" + tex.name + "\" (imagemap): \"string filename\" is required");
    const Param& fp = *p.find("filename");
    std::filesystem::path path(filename);
    if (path.is_relative()) path = std::filesystem::path(fp.loc.file).parent_path() / path;

    const std::string enc_name = p.get_string("encoding", "sRGB");
    const auto enc = ColorEncoding::parse(enc_name);
    if (!enc)
        p.fail(*p.find("encoding"), "unknown encoding \"" + enc_name +
                                        "\" (expected \"sRGB\", \"linear\" or \"gamma G\")");
    ImageTextureOptions opt;
    opt.mapping = mapping_params(tex);
    const std::string wrap = p.get_string("wrap", "repeat");
    const auto w = parse_wrap_mode(wrap);
    if (!w)
        p.fail(*p.find("wrap"), "unknown wrap \"" + wrap + "\" (expected repeat, clamp or black)");
    opt.wrap = *w;
    const std::string filter = p.get_string("filter", "bilinear");
    const auto f = parse_mip_filter(filter);
    if (!f)
        p.fail(*p.find("filter"),
               "unknown filter \"" + filter + "\" (expected bilinear, point, trilinear or ewa)");
    opt.filter = *f;
    opt.max_anisotropy = p.get_float("maxanisotropy", 8);
    if (!(opt.max_anisotropy >= 1) || !std::isfinite(opt.max_anisotropy))
        p.fail(*p.find("maxanisotropy"), "must be a finite number >= 1");
    opt.scale = p.get_float("scale", 1);
    opt.invert = p.get_bool("invert", false);
    opt.unbounded = type != SpectrumType::kAlbedo;

    RgbImage img;
    try {
        img = read_rgb_image(path.string(), *enc);
    } catch (const std::exception& e) {
        throw SceneError(fp.loc, "Texture \"" + tex.name + "\": " + e.what());
    }
    if (tex.value_type == "float") {  // a float texture's value is the texel's mean channel
        for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
            const float m = (img.rgb[i] + img.rgb[i + 1] + img.rgb[i + 2]) / 3;
            img.rgb[i] = img.rgb[i + 1] = img.rgb[i + 2] = m;
        }
    }
    return std::make_shared<ImageSpectrumTexture>(img, opt);
}

MaterialPtr make_thin_dielectric(const ParamDict& p) {
    return std::make_shared<ThinDielectricMaterial>(coating_eta(p, "eta"));
}

MaterialPtr make_diffuse_transmission(const ParamDict& p, const TextureLookup& textures) {
    auto r = spectrum_texture_param(p, "reflectance", SpectrumType::kAlbedo,
                                    std::make_shared<ConstantSpectrum>(0.25f), textures);
    auto t = spectrum_texture_param(p, "transmittance", SpectrumType::kAlbedo,
                                    std::make_shared<ConstantSpectrum>(0.25f), textures);
    const float scale = p.get_float("scale", 1.0f);
    if (!(scale >= 0 && std::isfinite(scale))) p.fail(*p.find("scale"), "must be ≥ 0");
    return std::make_shared<DiffuseTransmissionMaterial>(std::move(r), std::move(t), scale);
}

/// "displacement" and "normalmap" (every material type but mix, as pbrt-v4): m wrapped in a
/// BumpMaterial when either is given; m itself otherwise.
MaterialPtr with_shading_map(MaterialPtr m, const ParamDict& p, const TextureLookup& textures) {
    SpectrumTexturePtr displacement;
    if (const Param* d = p.find("displacement")) {
        if (d->type == "texture")
            displacement = lookup_texture(p, "displacement", textures, TextureKind::kFloat);
        else if (d->type == "float")
            displacement = constant_texture(
                std::make_shared<ConstantSpectrum>(p.get_float("displacement", 0)));
        else
            p.fail(*d, "must be a float or the name of a float texture");
    }
    std::shared_ptr<const ImageSpectrumTexture> normal_map;
    if (p.has("normalmap")) {
        const Param& fp = *p.find("normalmap");
        const std::string filename = p.get_string("normalmap", "");
        if (!filename.empty()) {  // pbrt-v4: an empty name means none
            std::filesystem::path path(filename);
            if (path.is_relative()) path = std::filesystem::path(fp.loc.file).parent_path() / path;
            RgbImage img;
            try {
                // pbrt-v4 reads normal maps with the linear encoding (8-bit: code / 255).
                img = read_rgb_image(path.string(), *ColorEncoding::parse("linear"));
            } catch (const std::exception& e) {
                p.fail(fp, e.what());
            }
            ImageTextureOptions opt;  // uv as given, repeat, bilinear, no scale
            opt.unbounded = true;
            opt.pyramid = false;  // pbrt-v4 reads normal maps at full resolution (Bilerp)
            normal_map = std::make_shared<ImageSpectrumTexture>(img, opt);
        }
    }
    if (!displacement && !normal_map) return m;
    return std::make_shared<BumpMaterial>(std::move(m), std::move(displacement),
                                          std::move(normal_map));
}

}  // namespace

MaterialPtr make_mix_material(const ParamDict& p, const TextureLookup& textures, MaterialPtr a,
                              MaterialPtr b) {
    auto amount = float_or_texture(
        p, "amount", 0.5f, [](float v) { return std::isfinite(v); }, "must be a finite number",
        textures);
    return std::make_shared<MixMaterial>(std::move(a), std::move(b), amount.as_texture());
}

MaterialPtr make_hair(const ParamDict& p, const TextureLookup& textures) {
    const auto in01 = [](float v) { return v >= 0 && v <= 1; };
    const auto positive = [](float v) { return v > 0; };
    const auto finite = [](float v) { return std::isfinite(v); };
    SpectrumTexturePtr sigma_a =
        spectrum_texture_param(p, "sigma_a", SpectrumType::kUnbounded, nullptr, textures);
    SpectrumTexturePtr reflectance =
        spectrum_texture_param(p, "reflectance", SpectrumType::kAlbedo, nullptr, textures);
    const bool has_eu = p.has("eumelanin"), has_pheo = p.has("pheomelanin");
    SpectrumTexturePtr eu, pheo;
    const auto nonneg = [](float v) { return v >= 0; };
    if (has_eu || !has_pheo)
        eu = float_or_texture(p, "eumelanin", has_eu || has_pheo ? 0.0f : 1.3f, nonneg,
                              "must be >= 0", textures)
                 .as_texture();
    if (has_pheo)
        pheo = float_or_texture(p, "pheomelanin", 0, nonneg, "must be >= 0", textures).as_texture();
    const auto mode = sigma_a       ? HairMaterial::Absorption::kSigmaA
                      : reflectance ? HairMaterial::Absorption::kReflectance
                                    : HairMaterial::Absorption::kMelanin;
    const auto ft = [&](const char* name, float def, bool (*ok)(float), const char* req) {
        return float_or_texture(p, name, def, ok, req, textures).as_texture();
    };
    return std::make_shared<HairMaterial>(
        mode, sigma_a ? sigma_a : reflectance, eu, pheo, ft("eta", 1.55f, positive, "must be > 0"),
        ft("beta_m", 0.3f, in01, "must lie in [0, 1]"), ft("beta_n", 0.3f, in01, "must lie in [0, 1]"),
        ft("alpha", 2.0f, finite, "must be finite"));
}

std::vector<std::string> supported_material_types() {
    return {"coatedconductor", "coateddiffuse", "conductor", "dielectric", "diffuse",
            "diffusetransmission", "hair", "interface", "mix", "thindielectric"};
}

MaterialPtr make_material(const std::string& type, const ParamDict& params,
                          const TextureLookup& textures, const FileLoc& loc) {
    const auto bumped = [&](MaterialPtr m) {
        return with_shading_map(std::move(m), params, textures);
    };
    if (type == "diffuse") return bumped(make_diffuse(params, textures));
    if (type == "dielectric") return bumped(make_dielectric(params, textures));
    if (type == "conductor") return bumped(make_conductor(params, textures));
    if (type == "coateddiffuse") return bumped(make_coated_diffuse(params, textures));
    if (type == "coatedconductor") return bumped(make_coated_conductor(params, textures));
    if (type == "thindielectric") return bumped(make_thin_dielectric(params));
    if (type == "diffusetransmission") return bumped(make_diffuse_transmission(params, textures));
    if (type == "hair") return bumped(make_hair(params, textures));
    if (type == "mix")
        throw SceneError(loc, "Material \"mix\" refers to named materials: the scene builder makes "
                              "it (make_mix_material)");
    if (type == "interface") return std::make_shared<InterfaceMaterial>();
    throw SceneError(loc, "unknown or unsupported Material \"" + type +
                              "\"; supported: " + join(supported_material_types()));
}

SpectrumTexturePtr make_spectrum_texture(const TextureEntity& tex, const TextureLookup& textures,
                                         SpectrumType type) {
    const std::string where = "Texture \"" + tex.name + "\" (" + tex.tex_class + ")";
    if (tex.tex_class == "constant") return texture_value(tex, "value", 1, textures, type);
    if (tex.tex_class == "checkerboard") {
        const int dim = tex.params.get_int("dimension", 2);
        if (dim != 2)
            tex.params.fail(*tex.params.find("dimension"),
                            "only 2D checkerboards are supported (dimension 2)");
        const UVMapping m = mapping_params(tex);
        return std::make_shared<CheckerboardTexture>(m,
                                                     texture_value(tex, "tex1", 1, textures, type),
                                                     texture_value(tex, "tex2", 0, textures, type));
    }
    if (tex.tex_class == "imagemap") return make_imagemap(tex, type);
    if (tex.tex_class == "scale")
        return std::make_shared<ScaleTexture>(texture_value(tex, "tex", 1, textures, type),
                                              float_texture_value(tex, "scale", 1, textures));
    if (tex.tex_class == "mix")
        return std::make_shared<MixTexture>(texture_value(tex, "tex1", 0, textures, type),
                                            texture_value(tex, "tex2", 1, textures, type),
                                            float_texture_value(tex, "amount", 0.5f, textures));
    if (tex.tex_class == "bilerp")
        return std::make_shared<BilerpTexture>(
            mapping_params(tex), texture_value(tex, "v00", 0, textures, type),
            texture_value(tex, "v01", 1, textures, type), texture_value(tex, "v10", 0, textures, type),
            texture_value(tex, "v11", 1, textures, type));
    throw SceneError(tex.loc, where + ": texture class \"" + tex.tex_class +
                                  "\" is not supported (supported: \"constant\", "
                                  "\"checkerboard\", \"imagemap\", \"scale\", \"mix\", \"bilerp\")");
}

}  // namespace tessera
