// Scene building with pbrt-v4 semantics (shared/PBRT_SEMANTICS.md). Each factory below documents
// the parameters it accepts; that block is the user manual for it.
#include "scene/scene_builder.h"

#include <cmath>
#include <map>
#include <set>

#include "geometry/alpha_mask.h"
#include "materials/diffuse.h"
#include "materials/microfacet.h"
#include "scene/material_factory.h"
#include "scene/medium_factory.h"
#include "scene/shape_factory.h"
#include "film/exr_io.h"
#include "lights/image_infinite_light.h"
#include "spectral/color.h"

namespace tessera {

namespace {

[[noreturn]] void unsupported(const SceneEntity& e, const std::string& directive,
                              const std::string& supported) {
    throw SceneError(e.loc, directive + " \"" + e.type + "\" is not supported by Tessera (supported: " +
                                supported + ")");
}

/// Parameters pbrt-v4 defines that we recognise but do not implement: an error (or, lenient,
/// a warning) when present with a non-default value.
void reject_unimplemented(const SceneEntity& e, const std::string& directive,
                          const std::vector<std::string>& names, const BuildOptions& o) {
    for (const auto& n : names) {
        const Param* p = e.params.find(n);
        if (!p) continue;
        p->used = true;
        const std::string msg = directive + " \"" + e.type + "\": parameter \"" + p->declaration() +
                                "\" is not implemented by Tessera";
        if (!o.lenient) throw SceneError(p->loc, msg + " (use --lenient to ignore it)");
        emit_warning(o.warnings, p->loc, msg + "; ignored (--lenient)");
    }
}

/// pbrt-v4 light emission: scale · S / Σȳ·S as a 1 nm table read at lround(λ); S defaults to
/// the colour space's illuminant. For an rgb parameter the normalisation uses only the colour
/// space illuminant (pbrt's SpectrumToPhotometric of an RGBIlluminantSpectrum).
SpectrumPtr normalised_emission(const ParamDict& params, const char* name, float scale,
                                const FileLoc& loc) {
    SpectrumPtr s = params.get_spectrum(name, SpectrumType::kIlluminant, nullptr);
    const bool is_rgb = params.type_of(name) == "rgb";
    const Spectrum& illuminant = *params.color_space().illuminant();
    if (!s) s = params.color_space().illuminant();
    const double photometric = is_rgb ? spectrum_to_photometric(illuminant)
                                      : spectrum_to_photometric(*s);
    if (!(photometric > 0))
        throw SceneError(loc, std::string("emission spectrum \"") + name +
                                  "\" has zero luminance (Σȳ·S = 0), so it cannot be normalised");
    return std::make_shared<DenselySampledSpectrum>(*s, float(scale / photometric));
}

/// A located error at parameter `name` when it is given and !ok (defaults are always valid).
void require(const ParamDict& params, const char* name, bool ok, const std::string& message) {
    if (ok) return;
    if (const Param* p = params.find(name)) params.fail(*p, message);
}

class Builder {
public:
    Builder(SceneDesc& desc, const BuildOptions& o) : desc_(desc), o_(o) {}

    BuiltScene build() {
        BuiltScene b;
        b.scene = std::make_unique<Scene>();
        scene_ = b.scene.get();
        settings_ = &b.settings;
        read_options();
        build_media();
        default_material_ = scene_->add_material(std::make_shared<DiffuseMaterial>(
            std::make_shared<ConstantSpectrumTexture>(std::make_shared<ConstantSpectrum>(0.5f))));
        for (auto& m : desc_.materials) materials_.push_back(make_material(m));
        for (auto& s : desc_.shapes) add_shape(s, Transform());
        // Object instancing with Embree instances: each object definition is built once in its
        // own BVH; an instance stores only its transform.
        std::vector<int> prototype(desc_.objects.size(), -1);
        for (auto& inst : desc_.instances) {
            int& p = prototype[size_t(inst.object_index)];
            if (p < 0) {
                p = scene_->create_prototype();
                for (auto& s : desc_.objects[size_t(inst.object_index)].shapes) {
                    if (s.area_light)
                        throw SceneError(s.area_light->loc,
                                         "AreaLightSource inside ObjectBegin \"" +
                                             desc_.objects[size_t(inst.object_index)].name +
                                             "\": emitters cannot be instanced (as in pbrt-v4)");
                    add_shape(s, Transform(), p);
                }
            }
            scene_->add_instance(p, inst.world_from_instance);
        }
        for (auto& l : desc_.lights) add_light(l);
        report_unused();
        return b;
    }

private:
    void read_options() {
        RenderSettings& st = *settings_;
        // --- Film "rgb" | "spectral" ------------------------------------------------------------
        // integer xresolution (1280), yresolution (720); string filename ("pbrt.exr");
        // float iso (100); float cropwindow [x0 x1 y0 y1]; string sensor ("cie1931" only);
        // float whitebalance (0 only); bool savefp16 (accepted; Tessera writes float EXRs);
        // spectral only: integer nbuckets (16), float lambdamin (360), lambdamax (830).
        auto& film = desc_.film;
        if (film.type != "rgb" && film.type != "spectral" && film.type != "gbuffer")
            unsupported(film, "Film", "rgb, spectral, gbuffer");
        // pbrt-v4 writes the film's RGB in the ColorSpace in effect at the Film directive.
        if (&film.params.color_space() != &RgbColorSpace::srgb())
            throw SceneError(film.loc, "Film \"" + film.type + "\": output colour space \"" +
                                           film.params.color_space().name() +
                                           "\" (the ColorSpace in effect at Film) is not "
                                           "supported: Tessera writes linear sRGB; give "
                                           "ColorSpace after Film to use it for rgb values only");
        st.width = film.params.get_int("xresolution", 1280);
        st.height = film.params.get_int("yresolution", 720);
        for (const char* n : {"xresolution", "yresolution"})
            if (const Param* p = film.params.find(n); p && film.params.get_int(n, 1) <= 0)
                film.params.fail(*p, "must be positive");
        if (st.width <= 0 || st.height <= 0)
            throw SceneError(film.loc, "Film: resolution must be positive");
        st.filename = film.params.get_string("filename", "pbrt.exr");
        const float iso = film.params.get_float("iso", 100);
        require(film.params, "iso", iso > 0 && std::isfinite(iso), "must be > 0");
        film.params.get_bool("savefp16", true);
        const std::string sensor = film.params.get_string("sensor", "cie1931");
        if (sensor != "cie1931")
            throw SceneError(film.params.find("sensor")->loc,
                             "Film: parameter \"string sensor\": only \"cie1931\" is supported");
        if (film.params.get_float("whitebalance", 0) != 0)
            reject_unimplemented(film, "Film", {"whitebalance"}, o_);
        const auto crop = film.params.get_floats("cropwindow");
        if (!crop.empty()) {
            if (crop.size() != 4)
                throw SceneError(film.params.find("cropwindow")->loc,
                                 "Film: parameter \"float cropwindow\" needs 4 values");
            // pbrt-v4 clamps to [0, 1]; an empty window would render nothing.
            const Param& cp = *film.params.find("cropwindow");
            for (float c : crop)
                if (!(c >= 0 && c <= 1)) film.params.fail(cp, "values must lie in [0, 1]");
            if (!(crop[0] < crop[1]) || !(crop[2] < crop[3]))
                film.params.fail(cp, "needs x0 < x1 and y0 < y1 (it is [x0 x1 y0 y1])");
            st.has_crop = true;
            for (int i = 0; i < 4; ++i) st.crop_window[i] = crop[size_t(i)];
        }
        if (film.type == "spectral") {
            st.spectral_film = true;
            try {
                st.layout = FilmLayout::custom(film.params.get_int("nbuckets", 16),
                                               film.params.get_float("lambdamin", 360),
                                               film.params.get_float("lambdamax", 830));
            } catch (const std::invalid_argument& e) {
                const Param* p = film.params.find("nbuckets");
                if (!p) p = film.params.find("lambdamin");
                if (!p) p = film.params.find("lambdamax");
                if (p) film.params.fail(*p, e.what());
                throw SceneError(film.loc, std::string("Film \"spectral\": ") + e.what());
            }
        }
        reject_unimplemented(film, "Film", {"maxcomponentvalue", "pixelbounds", "diagonal"}, o_);

        // --- Camera "perspective" ----------------------------------------------------------------
        // float fov (90) on the shorter image axis; float screenwindow [x0 x1 y0 y1];
        // float lensradius (0), focaldistance (1e6); float shutteropen (0), shutterclose (1).
        auto& cam = desc_.camera;
        // --- Camera "orthographic": the same parameters except fov (parallel rays along the view
        // direction from the screen window, [−1, 1] on the shorter axis in camera units).
        if (cam.type != "perspective" && cam.type != "orthographic")
            unsupported(cam, "Camera", "perspective, orthographic");
        const float open = cam.params.get_float("shutteropen", 0);
        const float close = cam.params.get_float("shutterclose", 1);
        require(cam.params, "shutterclose", close >= open,
                "must not be less than shutteropen (" + std::to_string(open) + ")");
        st.imaging_ratio = (close - open) * iso / 100;
        reject_unimplemented(cam, "Camera", {"frameaspectratio"}, o_);
        CameraParams& cp = st.camera;
        cp.camera_from_world = cam.camera_from_world;
        cp.orthographic = cam.type == "orthographic";
        if (!cp.orthographic) cp.fov_degrees = cam.params.get_float("fov", 90);
        if (!cp.orthographic)
            require(cam.params, "fov", cp.fov_degrees > 0 && cp.fov_degrees < 180,
                    "must lie in (0, 180) degrees");
        const auto sw = cam.params.get_floats("screenwindow");
        if (!sw.empty()) {
            if (sw.size() != 4)
                throw SceneError(cam.params.find("screenwindow")->loc,
                                 "Camera: parameter \"float screenwindow\" needs 4 values");
            if (!(sw[0] < sw[1]) || !(sw[2] < sw[3]))
                cam.params.fail(*cam.params.find("screenwindow"),
                                "needs x0 < x1 and y0 < y1 (it is [x0 x1 y0 y1])");
            cp.has_screen_window = true;
            for (int i = 0; i < 4; ++i) cp.screen_window[i] = sw[size_t(i)];
        }
        cp.lens_radius = cam.params.get_float("lensradius", 0);
        cp.focal_distance = cam.params.get_float("focaldistance", 1e6f);
        require(cam.params, "lensradius", cp.lens_radius >= 0 && std::isfinite(cp.lens_radius),
                "must be >= 0");
        require(cam.params, "focaldistance", cp.focal_distance > 0, "must be > 0");

        // --- Sampler -----------------------------------------------------------------------------
        // integer pixelsamples (16; 4 for "independent"); integer seed (overrides --seed as in
        // pbrt-v4). Every pbrt sampler type is accepted; Tessera always draws its samples from its
        // counter-based stream (independent uniform numbers), so only the noise pattern differs.
        auto& smp = desc_.sampler;
        static const std::set<std::string> samplers = {"independent", "zsobol", "sobol",
                                                       "paddedsobol", "halton", "pmj02bn",
                                                       "stratified"};
        if (!samplers.count(smp.type))
            unsupported(smp, "Sampler", "independent, zsobol, sobol, paddedsobol, halton, pmj02bn, stratified");
        const int pixelsamples =
            smp.params.get_int("pixelsamples", smp.type == "independent" ? 4 : 16);
        require(smp.params, "pixelsamples", pixelsamples >= 1, "must be >= 1");
        st.spp = uint64_t(pixelsamples);
        if (smp.params.has("seed")) {
            st.seed = uint64_t(smp.params.get_int("seed", 0));
            st.seed_from_file = true;
        }
        smp.params.get_bool("jitter", true);
        smp.params.get_int("xsamples", 4);
        smp.params.get_int("ysamples", 4);
        smp.params.get_string("randomization", "");
        // Tessera-specific (no pbrt-v4 sampler has them): bool adaptive (false), float
        // adaptivethreshold (0.01), integer adaptiveminspp (automatic), integer adaptivestep
        // (16); --adaptive and its flags override them (README "Adaptive sampling").
        st.adaptive = smp.params.get_bool("adaptive", false);
        const float athr = smp.params.get_float("adaptivethreshold", 0.01f);
        require(smp.params, "adaptivethreshold", athr > 0 && athr < 1, "must be in (0, 1)");
        if (smp.params.has("adaptivethreshold")) st.adaptive_threshold = athr;
        const int amin = smp.params.get_int("adaptiveminspp", 0);
        require(smp.params, "adaptiveminspp", amin == 0 || amin >= 2, "must be >= 2");
        st.adaptive_min_spp = uint64_t(amin);
        const int astep = smp.params.get_int("adaptivestep", 16);
        require(smp.params, "adaptivestep", astep >= 1, "must be >= 1");
        if (smp.params.has("adaptivestep")) st.adaptive_step = uint64_t(astep);

        // --- Integrator "path" | "volpath" | "direct" ---------------------------------------------
        // integer maxdepth (5); string lightsampler ("bvh": Tessera samples lights by power,
        // which has the same expectation); bool regularize (false only).
        // volpath: Tessera's volumetric path tracer (integrators/volpath_integrator.cpp) when
        // some shape has a MediumInterface or the camera sits in a medium; otherwise the path
        // integrator, which estimates the same integral (and keeps such renders bit-identical
        // to before media existed). "path" and "direct" ignore media, as pbrt-v4's path
        // integrator (a warning says so); "interface" surfaces are passed through.
        // "bdpt", "mlt", "sppm", "lightpath", "simplepath", "randomwalk" are other estimators of
        // the same image: rendered with "path" (their maxdepth kept), with one warning, and the
        // substitution recorded in the image header. "ambientocclusion" and "aov" compute other
        // images: refused. A --integrator flag (BuildOptions::integrator_override) replaces the
        // file's choice before any of this is checked.
        auto& integ = desc_.integrator;
        bool has_media = !desc_.camera_medium.empty();
        for (const auto& sh : desc_.shapes)
            has_media = has_media || !sh.medium_inside.empty() || !sh.medium_outside.empty();
        for (const auto& ob : desc_.objects)
            for (const auto& sh : ob.shapes)
                has_media = has_media || !sh.medium_inside.empty() || !sh.medium_outside.empty();
        static const std::set<std::string> same_image = {"bdpt",       "mlt",        "sppm",
                                                         "lightpath", "simplepath", "randomwalk"};
        st.integrator.max_depth = integ.params.get_int("maxdepth", 5);
        require(integ.params, "maxdepth", st.integrator.max_depth >= 0, "must be >= 0");
        if (!o_.integrator_override.empty()) {
            // The flag decides (make_integrator checks its name); the file's other integrator
            // parameters belong to an integrator that is not used.
            st.integrator.name = o_.integrator_override;
            for (const Param& p : integ.params.params()) p.used = true;
        } else if (same_image.count(integ.type)) {
            st.integrator.name = "path";
            st.integrator_substituted_from = integ.type;
            emit_warning(o_.warnings, integ.loc,
                         "Integrator \"" + integ.type + "\" is rendered with Tessera's \"path\" "
                         "integrator (same converged image, other noise; maxdepth " +
                             std::to_string(st.integrator.max_depth) +
                             " kept; the image header records it)");
            for (const Param& p : integ.params.params()) p.used = true;
        } else if (integ.type == "ambientocclusion" || integ.type == "aov") {
            throw SceneError(integ.loc, "Integrator \"" + integ.type +
                                            "\" computes another image than a light-transport "
                                            "render and is not supported by Tessera; choose one "
                                            "with --integrator path|direct|albedo|normal|depth");
        } else {
            if (integ.type != "path" && integ.type != "volpath" && integ.type != "direct")
                unsupported(integ, "Integrator",
                            "path, volpath, direct; bdpt, mlt, sppm, lightpath, simplepath and "
                            "randomwalk render as path; or override with --integrator");
            st.integrator.name = integ.type == "direct" ? "direct" : "path";
            if (integ.type == "volpath" && has_media) st.integrator.name = "volpath";
            integ.params.get_string("lightsampler", "bvh");
            if (integ.params.get_bool("regularize", false))
                reject_unimplemented(integ, "Integrator", {"regularize"}, o_);
        }

        if (has_media && st.integrator.name != "volpath" && (st.integrator.name == "path" || st.integrator.name == "direct"))
            emit_warning(o_.warnings, integ.loc,
                         "the scene has participating media but the \"" + st.integrator.name +
                             "\" integrator ignores them (as pbrt-v4's); use \"volpath\"");

        // --- PixelFilter box | triangle | gaussian | mitchell -------------------------------------
        // float xradius, yradius (must be equal; defaults box 0.5, triangle 2, gaussian 1.5,
        // mitchell 2); gaussian: float sigma (0.5); mitchell: float B, C (1/3 only).
        auto& flt = desc_.filter;
        static const std::set<std::string> filters = {"box", "triangle", "gaussian", "mitchell"};
        if (!filters.count(flt.type)) unsupported(flt, "PixelFilter", "box, triangle, gaussian, mitchell");
        st.filter = flt.type == "triangle" ? "tent" : flt.type;
        const float def_r = flt.type == "box" ? 0.5f : (flt.type == "gaussian" ? 1.5f : 2.0f);
        const float xr = flt.params.get_float("xradius", def_r);
        const float yr = flt.params.get_float("yradius", def_r);
        if (xr != yr)
            throw SceneError(flt.loc, "PixelFilter \"" + flt.type +
                                          "\": xradius and yradius differ; Tessera's filters are square");
        // The splatter reaches at most 31 pixels; 0 or less would silently mean the default.
        require(flt.params, "xradius", xr > 0 && xr <= 30, "must lie in (0, 30] pixels");
        require(flt.params, "yradius", yr > 0 && yr <= 30, "must lie in (0, 30] pixels");
        st.filter_radius = xr;
        st.filter_sigma = flt.params.get_float("sigma", 0.5f);
        require(flt.params, "sigma", st.filter_sigma > 0 && std::isfinite(st.filter_sigma),
                "must be > 0");
        if (std::abs(flt.params.get_float("B", 1.0f / 3) - 1.0f / 3) > 1e-6f ||
            std::abs(flt.params.get_float("C", 1.0f / 3) - 1.0f / 3) > 1e-6f)
            throw SceneError(flt.loc, "PixelFilter \"mitchell\": only B = C = 1/3 is supported");
    }

    /// Resolves a named texture of one kind (pbrt-v4's float and spectrum namespaces; each
    /// built once per name).
    SpectrumTexturePtr lookup_texture(const std::string& name, const FileLoc& where, TextureKind kind) {
        const bool is_float = kind == TextureKind::kFloat;
        const auto& names = is_float ? desc_.float_textures : desc_.spectrum_textures;
        const auto it = names.find(name);
        if (it == names.end())
            throw SceneError(where, std::string("no ") + (is_float ? "float" : "spectrum") +
                                        " texture named \"" + name + "\"");
        auto& cache = is_float ? float_textures_ : textures_;
        auto cached = cache.find(name);
        if (cached != cache.end()) return cached->second;
        const TextureEntity& entity = desc_.textures[size_t(it->second)];
        SpectrumTexturePtr t = make_spectrum_texture(entity, lookup());
        // pbrt-v4 filters image maps and checkerboards over the ray footprint: the
        // integrators then carry ray differentials (integrators/footprint.h).
        if (entity.tex_class == "imagemap" || entity.tex_class == "checkerboard")
            settings_->camera.texture_footprints = true;
        cache[name] = t;
        return t;
    }
    TextureLookup lookup() {
        return [this](const std::string& n, const FileLoc& w, TextureKind k) { return lookup_texture(n, w, k); };
    }

    // Materials: see scene/material_factory.cpp for every type and parameter.
    const Material* make_material(MaterialEntity& m) { return scene_->add_material(material_ptr(m, 0)); }

    // --- Material "mix": string materials [a b] (two MakeNamedMaterial names; "interface" is
    // refused as in pbrt-v4); float|texture amount (0.5) — see make_mix_material.
    MaterialPtr material_ptr(MaterialEntity& m, int depth) {
        if (m.type != "mix") {
            // pbrt-v4's bump mapping steps by the footprint (materials/bump.h).
            if (m.params.has("displacement")) settings_->camera.texture_footprints = true;
            return tessera::make_material(m.type, m.params, lookup(), m.loc);
        }
        const Param* names = m.params.find("materials");
        if (!names)
            throw SceneError(m.loc, "Material \"mix\": \"string materials\" (two named materials) is required");
        const std::vector<std::string> v = m.params.get_strings("materials");
        if (v.size() != 2)
            m.params.fail(*names, "needs exactly two material names, got " + std::to_string(v.size()));
        if (depth > 32) m.params.fail(*names, "mix materials nest more than 32 deep (a cycle?)");
        MaterialPtr ab[2];
        for (int i = 0; i < 2; ++i) {
            MaterialEntity* e = nullptr;  // the last definition of that name
            for (auto& cand : desc_.materials)
                if (cand.name == v[size_t(i)]) e = &cand;
            if (!e) m.params.fail(*names, "no named material \"" + v[size_t(i)] + "\"");
            if (e->type == "interface")
                m.params.fail(*names, "\"" + v[size_t(i)] + "\" is an \"interface\" material, which "
                                      "a mix cannot use");
            ab[i] = material_ptr(*e, depth + 1);
        }
        return make_mix_material(m.params, lookup(), ab[0], ab[1]);
    }

    const Material* material_for(const ShapeEntity& s) {
        return s.material_index < 0 ? default_material_ : materials_[size_t(s.material_index)];
    }

    // --- AreaLightSource "diffuse" --------------------------------------------------------------
    // spectrum|rgb|blackbody L (colour space illuminant); float scale (1); bool twosided (false);
    // float power (0 = off: scale ·= Φ / ((twosided ? 2 : 1) · area · π), per shape — and, as in
    // pbrt-v4, per triangle of a mesh).
    struct Emission {
        SpectrumPtr Le;
        bool two_sided = false;
        float power = 0;
        const ParamDict* params = nullptr;
        float scale = 1;
        FileLoc loc;
    };
    std::optional<Emission> emission(const ShapeEntity& s) {
        if (!s.area_light) return std::nullopt;
        const AreaLightEntity& a = *s.area_light;
        if (a.type != "diffuse") unsupported(a, "AreaLightSource", "diffuse");
        Emission e;
        e.two_sided = a.params.get_bool("twosided", false);
        e.scale = a.params.get_float("scale", 1);
        e.power = a.params.get_float("power", 0);
        require(a.params, "power", e.power >= 0, "must be >= 0 (0: off)");
        e.Le = normalised_emission(a.params, "L", e.scale, a.loc);
        e.params = &a.params;
        e.loc = a.loc;
        reject_unimplemented(a, "AreaLightSource", {"filename"}, o_);
        return e;
    }

    SpectrumPtr power_scaled(const Emission& e, float area) {
        if (e.power <= 0) return e.Le;
        const float k = e.power / ((e.two_sided ? 2 : 1) * area * kPi);
        return std::make_shared<ScaledSpectrum>(e.Le, k);
    }

    // --- Shape parameter "alpha", every shape type (inside object instances too):
    // float|texture alpha (1): pbrt-v4's cut-outs. α is evaluated at each hit (the shape's own
    // uv and point; instance space inside instances): α ≥ 1 hits, α ≤ 0 is invisible to every
    // ray (camera, indirect, shadow), 0 < α < 1 is hit with probability α, decided by a hash of
    // the ray and the hit (never the sample stream), so renders stay bit-reproducible. A texture
    // must be a float texture. On an area light the emission is masked too (see
    // DiffuseAreaLight); a constant α = 0 there makes an invisible emitter.
    /// The shape's mask; nullptr when opaque (absent, a constant ≥ 1, or a constant texture ≥ 1).
    AlphaMaskPtr alpha_mask(const ShapeEntity& s) {
        const Param* a = s.params.find("alpha");
        if (!a) return nullptr;
        float constant = 1;
        if (a->type == "texture") {
            const std::string name = s.params.get_texture("alpha");
            if (!desc_.float_textures.count(name))
                s.params.fail(*a, "no float texture named \"" + name + "\"" +
                                      (desc_.spectrum_textures.count(name)
                                           ? " (\"" + name + "\" is a spectrum texture; alpha "
                                             "needs a float texture)"
                                           : std::string()));
            const SpectrumTexturePtr tex = lookup_texture(name, a->loc, TextureKind::kFloat);
            const auto* c = dynamic_cast<const ConstantSpectrumTexture*>(tex.get());
            if (!c || !c->spectrum()->is_constant())
                return std::make_shared<AlphaMask>(
                    [tex](const SurfacePoint& sp) { return eval_float_texture(*tex, sp); });
            constant = eval_float_texture(*tex, SurfacePoint{});
        } else {
            constant = s.params.get_float("alpha", 1);
        }
        return constant < 1 ? std::make_shared<AlphaMask>(constant) : nullptr;
    }

    /// MakeNamedMedium entities → media (scene/medium_factory.cpp); the camera's medium.
    void build_media() {
        for (auto& m : desc_.media) media_[m.name] = scene_->add_medium(make_medium(m));
        scene_->set_camera_medium(medium_named(desc_.camera_medium, desc_.camera_medium_loc));
    }
    /// The medium called `name` ("" = vacuum); SceneError at the MediumInterface otherwise.
    const Medium* medium_named(const std::string& name, const FileLoc& loc) const {
        if (name.empty()) return nullptr;
        const auto it = media_.find(name);
        if (it != media_.end()) return it->second;
        std::string known;
        for (const auto& [n, m] : media_) known += (known.empty() ? "\"" : ", \"") + n + "\"";
        throw SceneError(loc, "MediumInterface: unknown medium \"" + name + "\" (" +
                                  (known.empty() ? std::string("no MakeNamedMedium before it")
                                                 : "defined: " + known) +
                                  ")");
    }

    /// Adds a shape to the top-level scene, or to prototype `proto` (>= 0) in instance space.
    void add_shape(ShapeEntity& s, const Transform& instance, int proto = -1) {
        scene_->set_current_media({medium_named(s.medium_inside, s.medium_loc),
                                   medium_named(s.medium_outside, s.medium_loc)});
        const Transform to_world = instance * s.world_from_object;
        const Material* mat = material_for(s);
        const auto em = emission(s);
        const std::string name = s.type + " @" + s.loc.to_string();
        const bool reverse = s.reverse_orientation;
        const AlphaMaskPtr alpha = alpha_mask(s);
        // Analytic shapes and bilinear patches: see scene/shape_factory.cpp for every type and
        // parameter. `power` normalises each shape (each patch) by its own area, as pbrt-v4.
        const auto add_analytic = [&](std::unique_ptr<AnalyticShape> shape) {
            if (proto >= 0) {
                scene_->add_prototype_shape(proto, std::move(shape), mat, name, alpha);
                return;
            }
            SpectrumPtr le;
            if (em) le = power_scaled(*em, shape->area());
            scene_->add_shape(std::move(shape), mat, le, em ? em->two_sided : false, name, alpha);
        };
        if (is_analytic_shape_type(s.type)) {
            add_analytic(make_analytic_shape(s.type, s.params, to_world, reverse));
        } else if (s.type == "bilinearmesh") {
            for (auto& patch : make_bilinear_mesh(s.params, s.loc, to_world, reverse))
                add_analytic(std::move(patch));
        } else if (s.type == "trianglemesh" || s.type == "plymesh") {
            // --- Shape "trianglemesh": point3 P; integer indices (optional for one triangle);
            // normal N; point2 uv. (vector3 S, integer faceIndices: accepted, unused.)
            // --- Shape "plymesh": string filename (ASCII or binary PLY, relative to the scene
            // file; triangles, and quads as bilinear patches) — see scene/shape_factory.cpp.
            MeshData md;
            if (s.type == "plymesh") {
                md = load_plymesh(s.params, s.loc);
            } else {
                md.p = s.params.get_point3s("P");
                md.indices = s.params.get_ints("indices");
                if (md.p.empty())
                    throw SceneError(s.loc, "Shape \"trianglemesh\": parameter \"point3 P\" is required");
                if (md.indices.empty()) {
                    if (md.p.size() != 3)
                        throw SceneError(s.loc, "Shape \"trianglemesh\": parameter \"integer indices\" is "
                                                "required unless P has exactly 3 points");
                    md.indices = {0, 1, 2};
                }
                md.n = s.params.get_normals("N");
                md.uv = s.params.get_point2s("uv");
                s.params.get_vector3s("S");
                s.params.get_ints("faceIndices");
            }
            // A PLY file's quads: bilinear patches made as "bilinearmesh" makes them, added after
            // the triangles (pbrt-v4's order), one shape and area light per patch.
            const auto add_quads = [&] {
                for (auto& patch :
                     make_bilinear_patches(md.p, md.quads, md.uv, md.n, to_world, reverse))
                    add_analytic(std::move(patch));
            };
            if (md.indices.empty()) return add_quads();  // a PLY file of quads only
            TriangleMesh mesh;
            try {
                mesh = make_triangle_mesh(to_world, reverse, md.p, md.indices, md.n, md.uv);
            } catch (const std::invalid_argument& e) {
                throw SceneError(s.loc, "Shape \"" + s.type + "\": " + e.what());
            }
            if (proto >= 0) {
                scene_->add_prototype_mesh(proto, std::move(mesh), mat, name, alpha);
                return add_quads();
            }
            std::function<SpectrumPtr(uint32_t)> per_tri;
            if (em && em->power > 0) {
                std::vector<float> areas;
                for (uint32_t t = 0; t < mesh.triangle_count(); ++t) areas.push_back(mesh.triangle_area(t));
                const Emission e = *em;
                per_tri = [this, e, areas](uint32_t t) { return power_scaled(e, areas[t]); };
            }
            scene_->add_mesh(std::move(mesh), mat, em ? em->Le : nullptr, em ? em->two_sided : false,
                             name, per_tri, alpha);
            add_quads();
        } else if (s.type == "curve") {
            // Shape "curve": see scene/shape_factory.cpp.
            if (em) throw SceneError(s.loc, "Shape \"curve\": curves cannot be area lights");
            if (alpha) s.params.fail(*s.params.find("alpha"), "alpha is not supported on curves");
            if (proto >= 0)
                throw SceneError(s.loc,
                                 "Shape \"curve\": curves inside object instances are not supported");
            scene_->add_curves(make_curve(s.params, s.loc, to_world), mat, name);
        } else {
            unsupported(s, "Shape", "sphere, disk, cylinder, cone, paraboloid, hyperboloid, bilinearmesh, trianglemesh, plymesh, curve");
        }
    }


    // --- LightSource "point": spectrum|rgb|blackbody I (colour space illuminant); float scale (1);
    // float power (scale ·= Φ/4π); point3 from (0,0,0).
    // --- LightSource "infinite" (uniform only for now): spectrum|rgb|blackbody L; float scale;
    // float illuminance (scale ·= E/π).
    void add_light(LightEntity& l) {
        if (l.type == "point") {
            float scale = l.params.get_float("scale", 1);
            const float power = l.params.get_float("power", 0);
            require(l.params, "power", power >= 0, "must be >= 0 (0: off)");
            if (power > 0) scale *= power / (4 * kPi);
            SpectrumPtr I = normalised_emission(l.params, "I", scale, l.loc);
            const Vec3f from = l.params.get_point3("from", {0, 0, 0});
            scene_->add_light(std::make_shared<PointLight>(l.world_from_light.point(from), I));
        } else if (l.type == "spot") {
            // --- LightSource "spot": spectrum I; float scale, power (scale ·= Φ / (2π((1 − cosₛ) +
            // (cosₛ − cosₑ)/2)) as pbrt-v4); point3 from (0,0,0), to (0,0,1); float coneangle (30),
            // conedelta (5) in degrees.
            float scale = l.params.get_float("scale", 1);
            const float cone = l.params.get_float("coneangle", 30);
            const float delta = l.params.get_float("conedelta", 5);
            const float power = l.params.get_float("power", 0);
            require(l.params, "power", power >= 0, "must be >= 0 (0: off)");
            require(l.params, "coneangle", cone > 0 && cone <= 180, "must lie in (0, 180] degrees");
            require(l.params, "conedelta", delta >= 0 && delta <= cone,
                    "must lie in [0, coneangle] degrees");
            if (power > 0) {
                const float ce = std::cos(cone * kPi / 180), cs = std::cos((cone - delta) * kPi / 180);
                scale *= power / (2 * kPi * ((1 - cs) + (cs - ce) / 2));
            }
            SpectrumPtr I = normalised_emission(l.params, "I", scale, l.loc);
            const Vec3f from = l.params.get_point3("from", {0, 0, 0});
            const Vec3f to = l.params.get_point3("to", {0, 0, 1});
            const Vec3f axis = l.world_from_light.vector(to - from);
            if (!(length(axis) > 0)) throw SceneError(l.loc, "LightSource \"spot\": from and to coincide");
            scene_->add_light(std::make_shared<SpotLight>(l.world_from_light.point(from), axis, I,
                                                          cone, delta));
        } else if (l.type == "distant") {
            // --- LightSource "distant": spectrum L; float scale; float illuminance (scale ·= E: the
            // irradiance of a surface facing the light then has Y = E); point3 from (0,0,0),
            // to (0,0,1): light travels from `from` towards `to`.
            float scale = l.params.get_float("scale", 1);
            const float e = l.params.get_float("illuminance", 0);
            require(l.params, "illuminance", e >= 0, "must be >= 0 (0: off)");
            if (e > 0) scale *= e;
            SpectrumPtr E = normalised_emission(l.params, "L", scale, l.loc);
            const Vec3f from = l.params.get_point3("from", {0, 0, 0});
            const Vec3f to = l.params.get_point3("to", {0, 0, 1});
            const Vec3f dir = l.world_from_light.vector(to - from);
            if (!(length(dir) > 0)) throw SceneError(l.loc, "LightSource \"distant\": from and to coincide");
            Scene* scene = scene_;
            scene_->add_after_commit([scene, dir, E] {
                scene->add_light(std::make_shared<DistantLight>(dir, E, scene->radius()));
            });
        } else if (l.type == "infinite" && l.params.has("filename")) {
            // --- LightSource "infinite" with string filename: an environment map in pbrt-v4's
            // equal-area octahedral layout (a square image, any format OpenImageIO reads, linear
            // RGB), RGBIlluminantSpectrum per texel; float scale; importance-sampled by texel
            // luminance and combined with BSDF sampling by MIS; float illuminance E: scale ·= E / E_map,
            // E_map the illuminance the map gives an upward (+z in light space) patch, so that
            // patch receives E. (pbrt-v4's code, lights.cpp:1641, weights texels by 2π/N instead
            // of the 4π/N solid angle each covers, which doubles the illuminance it documents;
            // Tessera gives the documented, physical value.)
            reject_unimplemented(l, "LightSource", {"portal"}, o_);
            const Param* fp = l.params.find("filename");
            std::string path = l.params.get_string("filename", "");
            if (!path.empty() && path[0] != '/') {
                const auto slash = fp->loc.file.find_last_of('/');
                if (slash != std::string::npos) path = fp->loc.file.substr(0, slash + 1) + path;
            }
            ImageData img;
            try {
                img = read_image(path);
            } catch (const std::exception& e) {
                l.params.fail(*fp, e.what());
            }
            if (img.width != img.height)
                l.params.fail(*fp, "environment maps must be square (pbrt-v4's equal-area "
                                   "octahedral layout); got " + std::to_string(img.width) + "x" +
                                   std::to_string(img.height));
            const int cr = std::max(0, img.channel_index("R")), cg = img.channel_index("G"),
                      cb = img.channel_index("B");
            std::vector<std::array<float, 3>> rgb(size_t(img.width) * img.height);
            for (int y = 0; y < img.height; ++y)
                for (int x = 0; x < img.width; ++x) {
                    auto& t = rgb[size_t(y) * img.width + x];
                    t[0] = img.value(img.x0 + x, img.y0 + y, cr);
                    t[1] = cg >= 0 ? img.value(img.x0 + x, img.y0 + y, cg) : t[0];
                    t[2] = cb >= 0 ? img.value(img.x0 + x, img.y0 + y, cb) : t[0];
                    // A NaN or infinite texel would poison the map's sampling distribution
                    // (and every pixel that sees it): refuse it by position.
                    for (int c = 0; c < 3; ++c)
                        if (!std::isfinite(t[c]))
                            l.params.fail(*fp, "texel (" + std::to_string(x) + ", " +
                                                   std::to_string(y) + ") channel " +
                                                   std::to_string(c) + " is " +
                                                   (std::isnan(t[c]) ? "NaN" : "infinite") +
                                                   "; an environment map needs finite values");
                }
            // The image's colour space (sRGB: Tessera reads no chromaticities) sets the texels'
            // illuminant and this normalisation, not the ColorSpace directive (pbrt-v4).
            float scale = l.params.get_float("scale", 1) /
                          float(spectrum_to_photometric(*RgbColorSpace::srgb().illuminant()));
            const float e = l.params.get_float("illuminance", 0);
            require(l.params, "illuminance", e >= 0, "must be >= 0 (0: off)");
            if (e > 0) {
                const double e_map = ImageInfiniteLight::upper_hemisphere_illuminance(rgb, img.width);
                if (!(e_map > 0))
                    l.params.fail(*l.params.find("illuminance"),
                                  "the map's upper hemisphere (+z) is black, so no scale gives it "
                                  "an illuminance");
                scale *= float(e / e_map);
            }
            Scene* scene = scene_;
            const Transform xf = l.world_from_light;
            const int n = img.width;
            scene_->add_after_commit([scene, rgb = std::move(rgb), n, scale, xf] {
                auto light = std::make_shared<ImageInfiniteLight>(rgb, n, scale, xf, scene->radius());
                scene->add_light(light);
                scene->add_infinite_light(light);
            });
        } else if (l.type == "infinite") {
            reject_unimplemented(l, "LightSource", {"portal"}, o_);
            float scale = l.params.get_float("scale", 1);
            const float e = l.params.get_float("illuminance", 0);
            require(l.params, "illuminance", e >= 0, "must be >= 0 (0: off)");
            if (e > 0) scale *= e / kPi;
            SpectrumPtr L = normalised_emission(l.params, "L", scale, l.loc);
            scene_->add_infinite_light(std::make_shared<UniformInfiniteLight>(L));
        } else {
            unsupported(l, "LightSource", "point, spot, distant, infinite");
        }
    }

    void report_unused() {
        auto report = [&](const ParamDict& p) { p.report_unused(o_.warnings); };
        report(desc_.camera.params);
        report(desc_.film.params);
        report(desc_.sampler.params);
        report(desc_.integrator.params);
        report(desc_.filter.params);
        for (auto& m : desc_.materials) report(m.params);
        for (auto& t : desc_.textures) {
            // A texture no material names was never built: one warning for it, not one per
            // parameter (its parameters were not "unused", the texture was).
            const auto& built = t.value_type == "float" ? float_textures_ : textures_;
            if (built.count(t.name)) {
                report(t.params);
            } else {
                emit_warning(o_.warnings, t.loc,
                             "Texture \"" + t.name + "\" is declared but never used");
            }
        }
        for (auto& s : desc_.shapes) {
            report(s.params);
            if (s.area_light) report(s.area_light->params);
        }
        for (auto& o : desc_.objects)
            for (auto& s : o.shapes) report(s.params);
        for (auto& l : desc_.lights) report(l.params);
        for (auto& m : desc_.media) report(m.params);
    }

    SceneDesc& desc_;
    const BuildOptions& o_;
    Scene* scene_ = nullptr;
    RenderSettings* settings_ = nullptr;
    const Material* default_material_ = nullptr;
    std::vector<const Material*> materials_;
    std::map<std::string, const Medium*> media_;
    std::map<std::string, SpectrumTexturePtr> textures_, float_textures_;
};

}  // namespace

BuiltScene build_scene(SceneDesc& desc, const BuildOptions& options) {
    return Builder(desc, options).build();
}

void finish_scene(BuiltScene& built, int width, int height, uint64_t spp) {
    CameraParams cp = built.settings.camera;
    cp.xres = width;
    cp.yres = height;
    cp.samples_per_pixel = spp;
    built.scene->set_camera(cp);
    built.scene->commit();
}

}  // namespace tessera
