// Shape directives → geometry: analytic quadrics and PLY meshes.
//
// Parameters (pbrt-v4 names and defaults; angles in degrees, lengths in object units):
//   Shape "sphere"      float radius (1), zmin (−radius), zmax (radius), phimax (360).
//                       zmin/zmax are swapped if reversed and clamped to [−radius, radius].
//   Shape "disk"        float height (0), radius (1), innerradius (0), phimax (360).
//                       The annulus innerradius ≤ ρ ≤ radius in the plane z = height; normal +z.
//   Shape "cylinder"    float radius (1), zmin (−1), zmax (1), phimax (360). Open tube.
//   Shape "cone"        (pbrt-v3) float radius (1), height (1), phimax (360). Base circle at
//                       z = 0, apex at z = height, no base cap.
//   Shape "paraboloid"  (pbrt-v3) float radius (1), zmin (0), zmax (1), phimax (360).
//                       z = zmax·ρ²/radius², clipped to zmin ≤ z ≤ zmax.
//   Shape "hyperboloid" (pbrt-v3) point3 p1 (0 0 0), p2 (1 1 1), phimax (360). The surface
//                       swept by the segment p1→p2 about the z axis (the defaults give a cone
//                       with its apex at the origin). Normals point away from the axis when
//                       p1.z < p2.z, towards it otherwise (pbrt-v3's ∂p/∂u × ∂p/∂v).
//   Shape "plymesh"     string filename (required; relative to the scene file's directory).
//                       ASCII or binary PLY; polygons are fan-triangulated; per-vertex normals
//                       and uv are used when present. "displacement" and "edgelength"
//                       (displacement mapping) are rejected as unsupported.
// Validation (SceneError naming the parameter): every value finite; radius > 0; phimax in
// (0, 360]; sphere/cylinder/paraboloid zmin ≠ zmax (after swapping; sphere after clamping);
// paraboloid zmin ≥ 0; disk 0 ≤ innerradius < radius; cone height > 0; hyperboloid
// p1.z ≠ p2.z. Orientation: normals are outward (per shape, above), flipped by
// ReverseOrientation xor a handedness-swapping object-to-world transform (pbrt).
#include "scene/shape_factory.h"

#include <cmath>
#include <filesystem>
#include <initializer_list>

#include "geometry/quadrics.h"
#include "geometry/sphere.h"

namespace tessera {

namespace {

std::string context_of(const ParamDict& params, const std::string& type) {
    return params.context().empty() ? "Shape \"" + type + "\"" : params.context();
}

/// Fails at the first of `names` the directive sets (the value that made the combination
/// invalid); defaults alone are always valid, so the fallback is only a safety net.
[[noreturn]] void bad(const ParamDict& params, const std::string& type,
                      std::initializer_list<const char*> names, const std::string& message) {
    for (const char* n : names)
        if (const Param* p = params.find(n)) params.fail(*p, message);
    throw SceneError(FileLoc{}, context_of(params, type) + ": " + message);
}

float finite_float(const ParamDict& params, const std::string& type, const char* name, float def) {
    const float v = params.get_float(name, def);
    if (!std::isfinite(v)) bad(params, type, {name}, "must be finite");
    return v;
}

float positive_radius(const ParamDict& params, const std::string& type) {
    const float r = finite_float(params, type, "radius", 1);
    if (!(r > 0)) bad(params, type, {"radius"}, "radius must be positive");
    return r;
}

float phimax_of(const ParamDict& params, const std::string& type) {
    const float phimax = finite_float(params, type, "phimax", 360);
    if (!(phimax > 0 && phimax <= 360)) bad(params, type, {"phimax"}, "must lie in (0, 360]");
    return phimax;
}

Vec3f finite_point(const ParamDict& params, const std::string& type, const char* name,
                   const Vec3f& def) {
    const Vec3f p = params.get_point3(name, def);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        bad(params, type, {name}, "must be finite");
    return p;
}

}  // namespace

bool is_analytic_shape_type(const std::string& type) {
    return type == "sphere" || type == "disk" || type == "cylinder" || type == "cone" ||
           type == "paraboloid" || type == "hyperboloid";
}

std::unique_ptr<AnalyticShape> make_analytic_shape(const std::string& type, const ParamDict& params,
                                                   const Transform& world_from_object,
                                                   bool reverse_orientation) {
    const bool flip = reverse_orientation != world_from_object.swaps_handedness();
    const Transform& m = world_from_object;
    if (type == "sphere") {
        const float r = positive_radius(params, type);
        const float z0 = finite_float(params, type, "zmin", -r);
        const float z1 = finite_float(params, type, "zmax", r);
        const float phimax = phimax_of(params, type);
        const float lo = std::clamp(std::min(z0, z1), -r, r),
                    hi = std::clamp(std::max(z0, z1), -r, r);
        if (!(lo < hi))
            bad(params, type, {"zmin", "zmax"},
                "zmin and zmax leave no part of the sphere (after clamping to [-radius, radius])");
        return std::make_unique<SphereShape>(m, r, z0, z1, phimax, flip);
    }
    if (type == "disk") {
        const float height = finite_float(params, type, "height", 0);
        const float r = positive_radius(params, type);
        const float ri = finite_float(params, type, "innerradius", 0);
        const float phimax = phimax_of(params, type);
        if (!(ri >= 0 && ri < r))
            bad(params, type, {"innerradius", "radius"}, "innerradius must lie in [0, radius)");
        return std::make_unique<DiskShape>(m, height, r, ri, phimax, flip);
    }
    if (type == "cylinder") {
        const float r = positive_radius(params, type);
        const float z0 = finite_float(params, type, "zmin", -1);
        const float z1 = finite_float(params, type, "zmax", 1);
        const float phimax = phimax_of(params, type);
        if (z0 == z1) bad(params, type, {"zmin", "zmax"}, "zmin and zmax must differ");
        return std::make_unique<CylinderShape>(m, r, z0, z1, phimax, flip);
    }
    if (type == "cone") {
        const float r = positive_radius(params, type);
        const float height = finite_float(params, type, "height", 1);
        const float phimax = phimax_of(params, type);
        if (!(height > 0)) bad(params, type, {"height"}, "height must be positive");
        return std::make_unique<ConeShape>(m, r, height, phimax, flip);
    }
    if (type == "paraboloid") {
        const float r = positive_radius(params, type);
        const float z0 = finite_float(params, type, "zmin", 0);
        const float z1 = finite_float(params, type, "zmax", 1);
        const float phimax = phimax_of(params, type);
        if (z0 == z1) bad(params, type, {"zmin", "zmax"}, "zmin and zmax must differ");
        if (std::min(z0, z1) < 0)
            bad(params, type, {z0 < z1 ? "zmin" : "zmax"},
                "the paraboloid has no part below z = 0");
        return std::make_unique<ParaboloidShape>(m, r, z0, z1, phimax, flip);
    }
    if (type == "hyperboloid") {
        const Vec3f p1 = finite_point(params, type, "p1", {0, 0, 0});
        const Vec3f p2 = finite_point(params, type, "p2", {1, 1, 1});
        const float phimax = phimax_of(params, type);
        if (p1.z == p2.z)
            bad(params, type, {"p2", "p1"},
                "p1 and p2 must differ in z (a flat ring is not supported)");
        return std::make_unique<HyperboloidShape>(m, p1, p2, phimax, flip);
    }
    return nullptr;
}

MeshData load_plymesh(const ParamDict& params, const FileLoc& loc) {
    const std::string ctx = context_of(params, "plymesh");
    for (const char* name : {"displacement", "edgelength"})
        if (const Param* p = params.find(name))
            params.fail(*p, "displacement mapping is not supported");
    const std::string filename = params.get_string("filename", "");
    if (filename.empty())
        throw SceneError(loc, ctx + ": parameter \"string filename\" is required");
    std::filesystem::path path(filename);
    const Param* fp = params.find("filename");
    if (path.is_relative() && fp && !fp->loc.file.empty())
        path = std::filesystem::path(fp->loc.file).parent_path() / path;
    try {
        return load_ply(path.lexically_normal().string());
    } catch (const std::runtime_error& e) {
        throw SceneError(loc, ctx + ": " + e.what());
    }
}

}  // namespace tessera
