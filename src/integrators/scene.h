// The immutable render scene: Embree acceleration structure, shapes, materials, lights, camera.
// Built once by scene/scene_builder; integrators query it from many threads.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/embree_scene.h"
#include "geometry/triangle_mesh.h"
#include "lights/light.h"
#include "lights/light_sampler.h"
#include "materials/material.h"
#include "media/medium.h"

namespace tessera {

/// A ray's closest surface hit with everything shading needs.
struct SurfaceHit {
    SurfacePoint sp;
    float t = 0;
    const Material* material = nullptr;
    const DiffuseAreaLight* light = nullptr;  ///< emitter at this point, if any
    uint32_t geom_id = 0, prim_id = 0;
    const std::string* shape_name = nullptr;  ///< for debug output
    /// The shape's media when it separates two (MediumInterface inside != outside); nullptr
    /// when the ray keeps the medium it travels in.
    const MediumInterface* media = nullptr;
};

class Scene {
public:
    Scene() = default;
    Scene(const Scene&) = delete;

    /// Closest hit; false when the ray escapes. Thread-safe.
    bool intersect(const Ray& ray, SurfaceHit& hit) const;
    /// True when nothing blocks the open segment between a and b. Thread-safe.
    bool unoccluded(const Vec3f& a, const Vec3f& ng_a, const Vec3f& b) const;
    /// Shadow test of a light sample taken at a (towards ls.p_light, or along ls.wi to infinity).
    bool unoccluded(const Vec3f& a, const Vec3f& ng_a, const LightSample& ls) const;
    /// Radius of a sphere around the scene's bounds (valid after commit()).
    float radius() const { return radius_; }
    Vec3f center() const { return center_; }
    /// The Embree bridge itself (the traversal-bound benchmark replays rays through it).
    const EmbreeScene& accel() const { return accel_; }

    // --- construction (single-threaded, before commit) ---
    /// Adds a mesh; per-triangle area lights are created when `emission` is set.
    /// `emission_for_triangle`, when given, supplies each triangle's own emission instead
    /// (pbrt-v4's `power` normalises every triangle of an emissive mesh separately).
    /// `alpha` (every add_*): the shape's cut-out mask, which rays and its area lights honour
    /// (geometry/alpha_mask.h); nullptr for an opaque shape.
    void add_mesh(TriangleMesh mesh, const Material* material, SpectrumPtr emission,
                  bool two_sided, const std::string& name,
                  const std::function<SpectrumPtr(uint32_t)>& emission_for_triangle = {},
                  AlphaMaskPtr alpha = nullptr);
    void add_shape(std::unique_ptr<AnalyticShape> shape, const Material* material,
                   SpectrumPtr emission, bool two_sided, const std::string& name,
                   AlphaMaskPtr alpha = nullptr);
    /// Adds curve segments (top level only; curves cannot be area lights or instanced).
    void add_curves(std::unique_ptr<CurveSet> curves, const Material* material,
                    const std::string& name);
    /// Object instancing: geometry added with a prototype index lives in that prototype's BVH
    /// (in instance space); add_instance places it. Prototypes cannot hold emitters.
    int create_prototype();
    void add_prototype_mesh(int prototype, TriangleMesh mesh, const Material* material,
                            const std::string& name, AlphaMaskPtr alpha = nullptr);
    void add_prototype_shape(int prototype, std::unique_ptr<AnalyticShape> shape,
                             const Material* material, const std::string& name,
                             AlphaMaskPtr alpha = nullptr);
    void add_instance(int prototype, const Transform& world_from_instance);
    const Material* add_material(MaterialPtr m);
    void add_light(LightPtr light);
    void add_infinite_light(std::shared_ptr<const InfiniteLight> light);
    void set_camera(const CameraParams& params);
    // --- participating media (media/medium.h) ---
    const Medium* add_medium(MediumPtr m);
    /// Geometry added after this call (meshes, shapes, prototype geometry) separates the media
    /// of `mi` when mi.is_transition(); otherwise it does not change the ray's medium.
    void set_current_media(const MediumInterface& mi);
    void set_camera_medium(const Medium* m) { camera_medium_ = m; }
    /// The medium camera rays start in (pbrt-v4: the outside medium current at Camera).
    const Medium* camera_medium() const { return camera_medium_; }
    /// True when some geometry separates media or the camera sits in one.
    bool has_media() const { return has_media_; }
    /// Runs f during commit(), after the BVH is built and radius() is known, before the light
    /// sampler is made (distant lights need the scene radius for their power).
    void add_after_commit(std::function<void()> f);
    /// Builds the BVH and the light sampler.
    void commit();

    const ProjectiveCamera& camera() const { return *camera_; }
    const PowerLightSampler& light_sampler() const { return *light_sampler_; }
    const std::vector<std::shared_ptr<const InfiniteLight>>& infinite_lights() const {
        return infinite_;
    }
    const std::vector<const Light*>& all_lights() const { return all_lights_; }
    size_t light_count() const { return all_lights_.size(); }
    size_t triangle_count() const { return triangles_; }
    /// Triangles as rendered, counting every instance's copy.
    size_t instanced_triangle_count() const { return instanced_triangles_; }

private:
    struct Geometry {
        const TriangleMesh* mesh = nullptr;
        const AnalyticShape* shape = nullptr;
        const CurveSet* curves = nullptr;
        const Material* material = nullptr;
        std::vector<const DiffuseAreaLight*> lights;  ///< per triangle, or [0] for the shape
        std::string name;
        const MediumInterface* media = nullptr;  ///< nullptr unless a medium transition
    };
    EmbreeScene accel_;
    std::vector<std::unique_ptr<TriangleMesh>> meshes_;
    std::vector<std::unique_ptr<AnalyticShape>> shapes_;
    std::vector<std::unique_ptr<CurveSet>> curve_sets_;
    std::vector<std::unique_ptr<Shape>> light_shapes_;
    std::vector<AlphaMaskPtr> alpha_masks_;  ///< kept alive for the Embree filters
    std::vector<MaterialPtr> materials_;
    std::vector<LightPtr> lights_;
    std::vector<const Light*> all_lights_;
    std::vector<std::shared_ptr<const InfiniteLight>> infinite_;
    std::vector<Geometry> geometries_;  ///< indexed by Embree geom id
    std::vector<std::vector<Geometry>> prototypes_;  ///< per prototype, by its geom ids
    struct Instance {
        int prototype = 0;
        Transform world_from_instance, instance_from_world;
    };
    std::vector<Instance> instances_;  ///< indexed by Embree instance (top-level geom) id
    size_t instanced_triangles_ = 0;
    std::vector<bool> prototype_committed_;
    std::unique_ptr<ProjectiveCamera> camera_;
    std::unique_ptr<PowerLightSampler> light_sampler_;
    size_t triangles_ = 0;
    float radius_ = 0;
    std::vector<std::function<void()>> pending_distant_;
    Vec3f center_;
    std::vector<MediumPtr> media_;
    std::vector<std::unique_ptr<MediumInterface>> media_interfaces_;
    const MediumInterface* current_media_ = nullptr;
    const Medium* camera_medium_ = nullptr;
    bool has_media_ = false;
};

}  // namespace tessera
