// Export of a parsed pbrt-v4 scene (SceneDesc) to POV-Ray 3.7 SDL, so that POV-Ray can render an
// independent reference of camera, geometry and direct lighting for Tessera's `direct` integrator.
#pragma once

#include <string>
#include <vector>

#include "scene/scene_desc.h"

namespace tessera {

struct PovExportOptions {
    int width = 0, height = 0;  ///< image size (0: the Film's resolution); only W/H matters
    std::vector<std::string>* warnings = nullptr;  ///< approximations made (may be null)
};

/// POV-Ray SDL for `desc`. Everything is written in pbrt's camera space (POV-Ray is left-handed
/// like pbrt: x right, y up, z forward), so the camera sits at the origin looking along +z with
/// `right x*W/H` and `angle` = the horizontal fov, 2·atan(aspect·tan(vfov/2)) (pbrt's fov is that
/// of the shorter axis). Radiometry is matched, not approximated, for these cases:
///  - `global_settings { assumed_gamma 1.0 ambient_light 0 }`;
///  - diffuse: pigment = linear sRGB of the reflectance under D65 (exact for flat spectra),
///    `finish { ambient 0 diffuse 1 brilliance 1 specular 0 phong 0 }`, so POV-Ray returns
///    pigment × colour × attenuation × cos θ;
///  - point light of intensity I (pbrt-v4: scale·S/Σȳ·S, `power` honoured): colour =
///    RGB(I)/(2π·10⁻⁶) with `fade_distance 1e-3 fade_power 2`, i.e. attenuation
///    2/(1 + (d/10⁻³)²) ≈ 2·10⁻⁶/d²: L = ρ/π · I cos θ / d² to ~10⁻⁶ relative;
///  - conductor with roughness 0: a mirror, `reflection` = the normal-incidence Fresnel
///    reflectance (or "reflectance" when given) as linear sRGB — exact when it does not vary
///    with angle (e.g. eta ≈ 1 with large k);
///  - area-light shapes: `emission` = RGB(L) (seen by the camera; they light nothing in POV-Ray).
/// Approximations (a warning each): dielectric as POV glass (POV-Ray lets shadow rays through:
/// no reference), spot lights, distant lights, the uniform infinite light (background only),
/// non-constant textures (grey 0.5). Shapes: sphere (partial spheres via clipped_by), disk
/// (disc), cylinder and cone (open), paraboloid and hyperboloid (quadric + clipped_by),
/// trianglemesh and plymesh (mesh2, in camera space). Object instances are expanded.
/// Throws SceneError for what cannot be exported (e.g. an unknown shape type), naming the
/// directive. Pure function of desc (reads PLY files); not thread-safe only in that ParamDict
/// lookups mark parameters used.
std::string export_pov(const SceneDesc& desc, const PovExportOptions& options = {});

/// The POV-Ray colour of a point light: linear sRGB of its intensity (film units, Y = Σȳ·I)
/// divided by 2π·10⁻⁶ (see export_pov).
Vec3d pov_point_light_colour(const Vec3d& rgb_intensity);

}  // namespace tessera
