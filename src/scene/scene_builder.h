// Turns a parsed SceneDesc into the render Scene plus the render settings the file asks for,
// applying pbrt-v4's semantics (light normalisation, defaults) and rejecting what Tessera does
// not support with errors that name file:line:col and the directive/parameter.
#pragma once

#include <memory>
#include <string>

#include "film/film_layout.h"
#include "geometry/camera.h"
#include "integrators/integrator.h"
#include "integrators/scene.h"
#include "scene/scene_desc.h"

namespace tessera {

/// What the scene file says about how to render (command-line flags override these).
struct RenderSettings {
    int width = 1280, height = 720;  ///< pbrt-v4 defaults
    uint64_t spp = 16;
    uint64_t seed = 0;
    bool seed_from_file = false;
    std::string filename = "pbrt.exr";
    std::string filter = "gaussian";
    float filter_radius = 1.5f;
    float filter_sigma = 0.5f;
    IntegratorOptions integrator;
    /// The file's Integrator type when Tessera renders it with another estimator of the same
    /// image ("bdpt" → path, …); empty otherwise. Recorded in the image header.
    std::string integrator_substituted_from;
    bool spectral_film = false;  ///< Film "spectral": layout from nbuckets/lambdamin/lambdamax
    FilmLayout layout = FilmLayout::from_preset("s8v");
    /// pbrt-v4's imagingRatio = (shutterclose − shutteropen) · iso / 100, applied to radiance.
    float imaging_ratio = 1;
    CameraParams camera;  ///< everything but the resolution, which finish_scene sets
    bool has_crop = false;
    float crop_window[4] = {0, 1, 0, 1};  ///< pbrt "cropwindow" x0 x1 y0 y1 in NDC
    /// Tessera-specific Sampler parameters of adaptive sampling (0 = not given; README).
    bool adaptive = false;
    double adaptive_threshold = 0;
    uint64_t adaptive_min_spp = 0, adaptive_step = 0;
};

struct BuildOptions {
    WarningSink warnings;
    /// Parameters Tessera knows but does not implement become warnings instead of errors.
    bool lenient = false;
    /// A --integrator flag: replaces the file's Integrator type before it is checked (so a
    /// file naming an integrator Tessera lacks still renders with the flag's choice).
    std::string integrator_override;
};

struct BuiltScene {
    std::unique_ptr<Scene> scene;
    RenderSettings settings;
};

/// Builds geometry, materials, lights; the camera is set up for settings' resolution, which the
/// caller may change before calling finish_camera. Throws SceneError.
BuiltScene build_scene(SceneDesc& desc, const BuildOptions& options);
/// Creates the camera for the final resolution and the render's samples per pixel (0:
/// unlimited; it scales the ray differentials of texture footprints as pbrt-v4's
/// max(1/8, 1/√spp)) and commits the scene (BVH build).
void finish_scene(BuiltScene& built, int width, int height, uint64_t spp = 1);

}  // namespace tessera
