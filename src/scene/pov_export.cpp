// SceneDesc → POV-Ray 3.7 SDL: camera, shapes (analytic and meshes) in pbrt camera space,
// diffuse/mirror/emissive finishes and lights with radiometry matched to Tessera's `direct`.
#include "scene/pov_export.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>

#include "geometry/ply_mesh.h"
#include "spectral/color.h"
#include "spectral/spectrum.h"

namespace tessera {

namespace {

constexpr double kPiD = 3.14159265358979323846;

std::string vec(const Vec3d& v) { return fmt::format("<{:.9g}, {:.9g}, {:.9g}>", v.x, v.y, v.z); }

/// POV-Ray's `matrix` is row-vector (p' = p·M, 4×3): the transpose of our column-vector 3×4.
std::string pov_matrix(const Transform& t) {
    const auto& m = t.matrix().m;
    return fmt::format(
        "matrix <{:.12g}, {:.12g}, {:.12g}, {:.12g}, {:.12g}, {:.12g}, {:.12g}, "
        "{:.12g}, {:.12g}, {:.12g}, {:.12g}, {:.12g}>",
        m[0][0], m[1][0], m[2][0], m[0][1], m[1][1], m[2][1], m[0][2], m[1][2], m[2][2], m[0][3],
        m[1][3], m[2][3]);
}

const Spectrum& d65_luminance_normalised() {
    static const SpectrumPtr d65 = named_spectrum("stdillum-D65");
    return *d65;
}

/// Linear sRGB of light reflected with spectral factor f(λ) under D65, normalised so that
/// f ≡ 1 gives (1, 1, 1): XYZ = Σ cmf·f·D65 / Σ ȳ·D65.
Vec3d reflectance_rgb(const std::function<double(double)>& f) {
    const Spectrum& d65 = d65_luminance_normalised();
    Vec3d xyz{0, 0, 0};
    double y = 0;
    for (int l = 360; l <= 830; ++l) {
        const Vec3d c = cie_xyz_bar(l);
        const double s = d65.eval(float(l));
        xyz = xyz + c * (s * f(l));
        y += c.y * s;
    }
    return xyz_to_linear_srgb(xyz * (1 / y));
}

/// Linear sRGB (film units: Y = Σȳ·S) of an emission parameter normalised as pbrt-v4 and
/// Tessera's scene builder do: scale · S / Σȳ·S (an rgb value: its illuminant only counts).
Vec3d emission_rgb(const ParamDict& p, const char* name, double scale) {
    SpectrumPtr s = p.get_spectrum(name, SpectrumType::kIlluminant, nullptr);
    const bool is_rgb = p.type_of(name) == "rgb";
    if (!s) s = named_spectrum("stdillum-D65");
    const double photometric =
        is_rgb ? spectrum_to_photometric(d65_luminance_normalised()) : spectrum_to_photometric(*s);
    if (!(photometric > 0)) return {0, 0, 0};
    Vec3d xyz{0, 0, 0};
    for (int l = 360; l <= 830; ++l) xyz = xyz + cie_xyz_bar(l) * double(s->eval(float(l)));
    return xyz_to_linear_srgb(xyz * (scale / photometric));
}

class Exporter {
  public:
    Exporter(const SceneDesc& d, const PovExportOptions& o) : d_(d), o_(o) {}

    std::string run() {
        camera();
        lights();
        for (const auto& s : d_.shapes) shape(s, Transform());
        for (const auto& inst : d_.instances) {
            if (inst.object_index < 0) continue;
            for (const auto& s : d_.objects[size_t(inst.object_index)].shapes)
                shape(s, inst.world_from_instance);
        }
        return head_.str() + body_.str();
    }

  private:
    void warn(const std::string& w) {
        body_ << "// warning: " << w << "\n";
        if (o_.warnings) o_.warnings->push_back(w);
    }

    void camera() {
        const CameraEntity& c = d_.camera;
        if (c.type != "perspective")
            throw SceneError(c.loc, "export-pov: Camera \"" + c.type +
                                        "\" cannot be exported (only perspective)");
        int w = o_.width, h = o_.height;
        if (w <= 0 || h <= 0) {
            w = d_.film.params.get_int("xresolution", 1280);
            h = d_.film.params.get_int("yresolution", 720);
        }
        const double fov = c.params.get_float("fov", 90);
        const double aspect = double(w) / h;
        // pbrt's fov spans the shorter image axis; POV-Ray's angle is always horizontal.
        const double t = std::tan(fov * kPiD / 360);
        const double hfov = aspect >= 1 ? 2 * std::atan(aspect * t) * 180 / kPiD : fov;
        if (c.params.get_float("lensradius", 0) > 0)
            warn("lensradius ignored: POV-Ray's camera is exported as a pinhole");
        int depth = d_.integrator.params.get_int("maxdepth", 5);
        head_ << "// Exported by `tessera export-pov` from "
              << (d_.files.empty() ? "?" : d_.files[0])
              << "\n// Render (linear half-float EXR; box-filtered by rendering k times larger):\n"
              << fmt::format("//   povray +I<file>.pov +O<out>.exr +FE +W{} +H{} -D -A -J -V\n", w,
                             h)
              << "// Everything is in pbrt camera space (x right, y up, z forward).\n"
              << fmt::format(
                     "#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 ambient_light 0 "
                     "max_trace_level {} }}\n",
                     std::max(1, depth + 1))
              << "background { rgb <0, 0, 0> }\n"
              << fmt::format(
                     "camera {{\n    perspective\n    location <0, 0, 0>\n    direction "
                     "<0, 0, 1>\n    up <0, 1, 0>\n    right <{:.12g}, 0, 0>\n    angle "
                     "{:.12g}\n}}\n",
                     aspect, hfov);
    }

    Transform to_camera(const Transform& world_from_x) const {
        return d_.camera.camera_from_world * world_from_x;
    }

    void lights() {
        for (const LightEntity& l : d_.lights) {
            const Transform m = to_camera(l.world_from_light);
            double scale = l.params.get_float("scale", 1);
            if (l.type == "point") {
                const double power = l.params.get_float("power", 0);
                if (power > 0) scale *= power / (4 * kPiD);
                const Vec3d rgb = emission_rgb(l.params, "I", scale);
                const Vec3d from = m.point(Vec3d(l.params.get_point3("from", {0, 0, 0})));
                body_ << fmt::format(
                    "light_source {{ {} color rgb {} fade_distance 1e-3 "
                    "fade_power 2 }}\n",
                    vec(from), vec(pov_point_light_colour(rgb)));
            } else if (l.type == "spot") {
                const Vec3d rgb = emission_rgb(l.params, "I", scale);
                const Vec3d from = m.point(Vec3d(l.params.get_point3("from", {0, 0, 0})));
                const Vec3d to = m.point(Vec3d(l.params.get_point3("to", {0, 0, 1})));
                const double cone = l.params.get_float("coneangle", 30);
                const double delta = l.params.get_float("conedelta", 5);
                warn("spot light: POV-Ray's spotlight falloff differs from pbrt's smoothstep");
                body_ << fmt::format(
                    "light_source {{ {} color rgb {} spotlight point_at {} "
                    "radius {:.9g} falloff {:.9g} tightness 0 fade_distance "
                    "1e-3 fade_power 2 }}\n",
                    vec(from), vec(pov_point_light_colour(rgb)), vec(to), cone - delta, cone);
            } else if (l.type == "distant") {
                const Vec3d rgb = emission_rgb(l.params, "L", scale);
                const Vec3d from = m.point(Vec3d(l.params.get_point3("from", {0, 0, 0})));
                const Vec3d to = m.point(Vec3d(l.params.get_point3("to", {0, 0, 1})));
                const Vec3d dir = from - to;
                // No fade: POV-Ray gives pigment·colour·cos θ, pbrt ρ/π·E·cos θ.
                body_ << fmt::format("light_source {{ {} color rgb {} parallel point_at {} }}\n",
                                     vec(to + dir * (1e6 / std::max(1e-30, length(dir)))),
                                     vec(rgb * (1 / kPiD)), vec(to));
                warn("distant light: \"illuminance\" not honoured; exported with its L");
            } else if (l.type == "infinite") {
                const Vec3d rgb = emission_rgb(l.params, "L", scale);
                warn(
                    "infinite light: only the background is exported (POV-Ray has no "
                    "environment lighting without radiosity)");
                body_ << "background { rgb " << vec(rgb) << " }\n";
            } else {
                throw SceneError(l.loc,
                                 "export-pov: LightSource \"" + l.type + "\" cannot be exported");
            }
        }
    }

    std::string material(const ShapeEntity& s) {
        if (s.area_light) {
            const ParamDict& p = s.area_light->params;
            const Vec3d le = emission_rgb(p, "L", p.get_float("scale", 1));
            if (p.get_float("power", 0) > 0)
                warn("area light \"power\" not honoured (exported with its L and scale)");
            return fmt::format(
                "texture {{ pigment {{ rgb <1, 1, 1> }} finish {{ ambient 0 "
                "diffuse 0 specular 0 phong 0 emission rgb {} }} }}",
                vec(le));
        }
        if (s.material_index < 0) return diffuse_finish({0.5, 0.5, 0.5});
        const MaterialEntity& m = d_.materials[size_t(s.material_index)];
        const ParamDict& p = m.params;
        if (m.type == "diffuse") return diffuse_finish(albedo_rgb(p, "reflectance", 0.5));
        if (m.type == "conductor") {
            // A textured roughness counts as rough (POV-Ray's mirror has no roughness at all).
            auto rough_of = [&](const char* name) {
                return p.type_of(name) == "texture" ? 1.0 : double(p.get_float(name, 0));
            };
            const double rough =
                std::max({rough_of("roughness"), rough_of("uroughness"), rough_of("vroughness")});
            if (rough > 0) warn("rough conductor exported as a perfect mirror");
            Vec3d r;
            if (p.has("reflectance")) {
                r = albedo_rgb(p, "reflectance", 1);
            } else {
                SpectrumPtr eta =
                    p.get_spectrum("eta", SpectrumType::kUnbounded, named_spectrum("metal-Cu-eta"));
                SpectrumPtr k =
                    p.get_spectrum("k", SpectrumType::kUnbounded, named_spectrum("metal-Cu-k"));
                r = reflectance_rgb([&](double l) {
                    const double n = eta->eval(float(l)), kk = k->eval(float(l));
                    return ((n - 1) * (n - 1) + kk * kk) / ((n + 1) * (n + 1) + kk * kk);
                });
            }
            return fmt::format(
                "texture {{ pigment {{ rgb <0, 0, 0> }} finish {{ ambient 0 "
                "diffuse 0 specular 0 phong 0 reflection {{ rgb {} }} }} }}",
                vec(r));
        }
        if (m.type == "dielectric") {
            warn(
                "dielectric exported as POV-Ray glass: not a physical reference (POV-Ray lets "
                "shadow rays through)");
            const double eta = p.type_of("eta") == "float" ? p.get_float("eta", 1.5) : 1.5;
            return fmt::format(
                "texture {{ pigment {{ rgbf <1, 1, 1, 1> }} finish {{ ambient 0 "
                "diffuse 0 specular 0 phong 0 reflection {{ 0 1 fresnel on }} "
                "conserve_energy }} }} interior {{ ior {:.9g} }}",
                eta);
        }
        warn("Material \"" + m.type + "\" exported as grey 0.5 diffuse");
        return diffuse_finish({0.5, 0.5, 0.5});
    }

    Vec3d albedo_rgb(const ParamDict& p, const char* name, double def) {
        if (p.type_of(name) == "texture") {
            const std::string tex = p.get_texture(name);
            const auto it = d_.spectrum_textures.find(tex);
            if (it != d_.spectrum_textures.end()) {
                const TextureEntity& t = d_.textures[size_t(it->second)];
                if (t.tex_class == "constant") return albedo_rgb(t.params, "value", 1);
            }
            warn("texture \"" + tex + "\" exported as grey 0.5");
            return {0.5, 0.5, 0.5};
        }
        if (p.type_of(name) == "rgb") return Vec3d(p.get_rgb(name, {0.5f, 0.5f, 0.5f}));
        SpectrumPtr s = p.get_spectrum(name, SpectrumType::kAlbedo, nullptr);
        if (!s) return {def, def, def};
        return reflectance_rgb([&](double l) { return double(s->eval(float(l))); });
    }

    static std::string diffuse_finish(const Vec3d& rgb) {
        return fmt::format(
            "texture {{ pigment {{ rgb {} }} finish {{ ambient 0 diffuse 1 "
            "brilliance 1 specular 0 phong 0 }} }}",
            vec(rgb));
    }

    void shape(const ShapeEntity& s, const Transform& instance) {
        const Transform m = to_camera(instance * s.world_from_object);
        const ParamDict& p = s.params;
        const std::string tex = material(s);
        const std::string mat = pov_matrix(m);
        const std::string& t = s.type;
        if (p.has("alpha") && (p.type_of("alpha") == "texture" || p.get_float("alpha", 1) < 1))
            warn("Shape \"" + t + "\": alpha cut-out exported as opaque");
        if (t == "sphere") {
            const double r = p.get_float("radius", 1);
            const double zmin = p.get_float("zmin", float(-r)),
                         zmax = p.get_float("zmax", float(r));
            if (p.get_float("phimax", 360) < 360) warn("sphere phimax < 360 exported as full");
            std::string clip;
            if (zmin > -r || zmax < r)
                clip = fmt::format(
                    " clipped_by {{ box {{ <{0}, {0}, {1:.9g}>, <{2}, {2}, "
                    "{3:.9g}> }} }}",
                    -1.01 * r, zmin, 1.01 * r, zmax);
            body_ << fmt::format("sphere {{ <0, 0, 0>, {:.9g}{} {} {} }}\n", r, clip, tex, mat);
        } else if (t == "disk") {
            const double h = p.get_float("height", 0), r = p.get_float("radius", 1);
            const double ri = p.get_float("innerradius", 0);
            if (p.get_float("phimax", 360) < 360) warn("disk phimax < 360 exported as full");
            body_ << fmt::format("disc {{ <0, 0, {:.9g}>, <0, 0, 1>, {:.9g}, {:.9g} {} {} }}\n", h,
                                 r, ri, tex, mat);
        } else if (t == "cylinder") {
            const double r = p.get_float("radius", 1);
            const double z0 = p.get_float("zmin", -1), z1 = p.get_float("zmax", 1);
            if (p.get_float("phimax", 360) < 360) warn("cylinder phimax < 360 exported as full");
            body_ << fmt::format(
                "cylinder {{ <0, 0, {:.9g}>, <0, 0, {:.9g}>, {:.9g} open {} {} }}\n",
                std::min(z0, z1), std::max(z0, z1), r, tex, mat);
        } else if (t == "cone") {
            const double r = p.get_float("radius", 1), h = p.get_float("height", 1);
            if (p.get_float("phimax", 360) < 360) warn("cone phimax < 360 exported as full");
            body_ << fmt::format("cone {{ <0, 0, 0>, {:.9g}, <0, 0, {:.9g}>, 0 open {} {} }}\n", r,
                                 h, tex, mat);
        } else if (t == "paraboloid") {
            // pbrt: k(x² + y²) − z = 0 with k = zmax / r², for zmin ≤ z ≤ zmax.
            const double r = p.get_float("radius", 1);
            const double z0 = p.get_float("zmin", 0), z1 = p.get_float("zmax", 1);
            const double k = z1 / (r * r);
            body_ << fmt::format(
                "quadric {{ <{0:.12g}, {0:.12g}, 0>, <0, 0, 0>, <0, 0, -1>, 0 "
                "clipped_by {{ box {{ <{1}, {1}, {2:.9g}>, <{3}, {3}, {4:.9g}> }} }}"
                " {5} {6} }}\n",
                k, -1.01 * r, z0, 1.01 * r, z1, tex, mat);
        } else if (t == "hyperboloid") {
            hyperboloid(p, tex, mat);
        } else if (t == "trianglemesh" || t == "plymesh") {
            MeshData md;
            if (t == "trianglemesh") {
                md.p = p.get_point3s("P");
                md.indices = p.get_ints("indices");
                md.n = p.get_normals("N");
                if (md.indices.empty() && md.p.size() == 3) md.indices = {0, 1, 2};
            } else {
                std::filesystem::path f = p.get_string("filename", "");
                if (f.is_relative()) f = std::filesystem::path(s.loc.file).parent_path() / f;
                md = load_ply(f.string());
                triangulate_quads(md);  // POV-Ray has no bilinear patches
            }
            mesh(md, m, tex);
        } else {
            throw SceneError(s.loc, "export-pov: Shape \"" + t + "\" cannot be exported");
        }
    }

    void hyperboloid(const ParamDict& p, const std::string& tex, const std::string& mat) {
        // The surface swept by rotating the segment p1→p2 about z (Tessera's definition): at
        // height z, s = (z − z1)/Δz and x² + y² = |q + s·e|² with q = p1.xy, e = (p2 − p1).xy,
        // i.e. x² + y² − E·u² − F·u − |q|² = 0 for u = z − z1, E = |e|²/Δz², F = 2 q·e/Δz.
        const Vec3d p1 = Vec3d(p.get_point3("p1", {0, 0, 0}));
        const Vec3d p2 = Vec3d(p.get_point3("p2", {1, 1, 1}));
        if (p.get_float("phimax", 360) < 360) warn("hyperboloid phimax < 360 exported as full");
        const double dz = p2.z - p1.z;
        if (dz == 0) {
            warn("hyperboloid with p1.z = p2.z (an annulus) cannot be exported; skipped");
            return;
        }
        const double qx = p1.x, qy = p1.y, ex = p2.x - p1.x, ey = p2.y - p1.y;
        const double qq = qx * qx + qy * qy, qe = qx * ex + qy * ey, ee = ex * ex + ey * ey;
        const double e = ee / (dz * dz), f = 2 * qe / dz, z1 = p1.z;
        const double cz = 2 * e * z1 - f, j = -e * z1 * z1 + f * z1 - qq;
        const double rmax = std::max(std::hypot(p1.x, p1.y), std::hypot(p2.x, p2.y));
        const double zmin = std::min(p1.z, p2.z), zmax = std::max(p1.z, p2.z);
        body_ << fmt::format(
            "quadric {{ <1, 1, {0:.12g}>, <0, 0, 0>, <0, 0, {1:.12g}>, {2:.12g} "
            "clipped_by {{ box {{ <{3}, {3}, {4:.9g}>, <{5}, {5}, {6:.9g}> }} }}"
            " {7} {8} }}\n",
            -e, cz, j, -1.01 * rmax, zmin, 1.01 * rmax, zmax, tex, mat);
    }

    void mesh(const MeshData& md, const Transform& m, const std::string& tex) {
        body_ << "mesh2 {\n    vertex_vectors { " << md.p.size();
        for (const Vec3f& v : md.p) body_ << ", " << vec(m.point(Vec3d(v)));
        body_ << " }\n";
        if (md.n.size() == md.p.size()) {
            body_ << "    normal_vectors { " << md.n.size();
            for (const Vec3f& n : md.n) {
                Vec3d t = m.normal(Vec3d(n));
                body_ << ", " << vec(t * (1 / std::max(1e-30, length(t))));
            }
            body_ << " }\n";
        }
        body_ << "    face_indices { " << md.indices.size() / 3;
        for (size_t i = 0; i + 2 < md.indices.size(); i += 3)
            body_ << fmt::format(", <{}, {}, {}>", md.indices[i], md.indices[i + 1],
                                 md.indices[i + 2]);
        body_ << " }\n    " << tex << "\n}\n";
    }

    const SceneDesc& d_;
    const PovExportOptions& o_;
    std::ostringstream head_, body_;
};

}  // namespace

Vec3d pov_point_light_colour(const Vec3d& rgb) { return rgb * (1 / (2 * kPiD * 1e-6)); }

std::string export_pov(const SceneDesc& desc, const PovExportOptions& options) {
    return Exporter(desc, options).run();
}

}  // namespace tessera
