// Scene assembly and ray queries that turn Embree hits into shading points.
#include "integrators/scene.h"

#include <stdexcept>

namespace tessera {

namespace {

/// Whether a hit needs dpdv, dndu, dndv: bump and normal maps, and every hit of a scene with
/// texture footprints (dpdu, dpdv give the uv derivatives; specular bounces bend their
/// differentials with dndu, dndv).
bool full_derivatives(const ProjectiveCamera& camera, const Material* m) {
    return camera.texture_footprints() || (m && m->maps_shading());
}

/// A triangle hit's surface point with the derivatives its shading reads: all of them for bump
/// maps and footprints, ∂p/∂u and ∂p/∂v for a material whose frame uses the tangent, none for a
/// Lambertian surface (the other values are surface_at's, bit for bit).
SurfacePoint mesh_hit(const TriangleMesh& mesh, uint32_t tri, float b1, float b2, bool full,
                      const Material* m) {
    if (full) return mesh.surface_at(tri, b1, b2);
    SurfacePoint sp = mesh.point_at(tri, b1, b2);
    if (!m || m->uses_tangents()) mesh.triangle_derivatives(tri, sp.dpdu, sp.dpdv);
    return sp;
}

}  // namespace

void Scene::add_mesh(TriangleMesh mesh, const Material* material, SpectrumPtr emission,
                     bool two_sided, const std::string& name,
                     const std::function<SpectrumPtr(uint32_t)>& emission_for_triangle,
                     AlphaMaskPtr alpha) {
    if (alpha) alpha_masks_.push_back(alpha);
    meshes_.push_back(std::make_unique<TriangleMesh>(std::move(mesh)));
    const TriangleMesh* m = meshes_.back().get();
    Geometry g;
    g.mesh = m;
    g.material = material;
    g.name = name;
    g.media = current_media_;
    if (emission) {
        for (uint32_t t = 0; t < m->triangle_count(); ++t) {
            light_shapes_.push_back(std::make_unique<TriangleShape>(m, t));
            auto light = std::make_shared<DiffuseAreaLight>(
                light_shapes_.back().get(), emission_for_triangle ? emission_for_triangle(t) : emission,
                two_sided, alpha);
            g.lights.push_back(light.get());
            add_light(light);
        }
    }
    triangles_ += m->triangle_count();
    instanced_triangles_ += m->triangle_count();
    const uint32_t id = accel_.add_mesh(*m, -1, alpha.get());
    if (geometries_.size() <= id) geometries_.resize(id + 1);
    geometries_[id] = std::move(g);
}

void Scene::add_shape(std::unique_ptr<AnalyticShape> shape, const Material* material,
                      SpectrumPtr emission, bool two_sided, const std::string& name,
                      AlphaMaskPtr alpha) {
    if (alpha) alpha_masks_.push_back(alpha);
    shapes_.push_back(std::move(shape));
    const AnalyticShape* s = shapes_.back().get();
    Geometry g;
    g.shape = s;
    g.material = material;
    g.name = name;
    g.media = current_media_;
    if (emission) {
        auto light = std::make_shared<DiffuseAreaLight>(s, emission, two_sided, alpha);
        g.lights.push_back(light.get());
        add_light(light);
    }
    const uint32_t id = accel_.add_analytic(s, -1, alpha.get());
    if (geometries_.size() <= id) geometries_.resize(id + 1);
    geometries_[id] = std::move(g);
}

void Scene::add_curves(std::unique_ptr<CurveSet> curves, const Material* material,
                       const std::string& name) {
    curve_sets_.push_back(std::move(curves));
    Geometry g;
    g.curves = curve_sets_.back().get();
    g.material = material;
    g.name = name;
    const uint32_t id = accel_.add_curves(*g.curves);
    if (geometries_.size() <= id) geometries_.resize(id + 1);
    geometries_[id] = std::move(g);
}

int Scene::create_prototype() {
    prototypes_.emplace_back();
    const int id = accel_.create_prototype();
    if (id != int(prototypes_.size()) - 1) throw std::logic_error("prototype ids out of step");
    return id;
}

void Scene::add_prototype_mesh(int prototype, TriangleMesh mesh, const Material* material,
                               const std::string& name, AlphaMaskPtr alpha) {
    if (alpha) alpha_masks_.push_back(alpha);
    meshes_.push_back(std::make_unique<TriangleMesh>(std::move(mesh)));
    Geometry g;
    g.mesh = meshes_.back().get();
    g.material = material;
    g.name = name;
    g.media = current_media_;
    triangles_ += g.mesh->triangle_count();
    const uint32_t id = accel_.add_mesh(*g.mesh, prototype, alpha.get());
    auto& geoms = prototypes_.at(size_t(prototype));
    if (geoms.size() <= id) geoms.resize(id + 1);
    geoms[id] = std::move(g);
}

void Scene::add_prototype_shape(int prototype, std::unique_ptr<AnalyticShape> shape,
                                const Material* material, const std::string& name,
                                AlphaMaskPtr alpha) {
    if (alpha) alpha_masks_.push_back(alpha);
    shapes_.push_back(std::move(shape));
    Geometry g;
    g.shape = shapes_.back().get();
    g.material = material;
    g.name = name;
    g.media = current_media_;
    const uint32_t id = accel_.add_analytic(g.shape, prototype, alpha.get());
    auto& geoms = prototypes_.at(size_t(prototype));
    if (geoms.size() <= id) geoms.resize(id + 1);
    geoms[id] = std::move(g);
}

void Scene::add_instance(int prototype, const Transform& world_from_instance) {
    if (prototype_committed_.size() < prototypes_.size()) prototype_committed_.resize(prototypes_.size());
    if (!prototype_committed_[size_t(prototype)]) {
        accel_.commit_prototype(prototype);
        prototype_committed_[size_t(prototype)] = true;
    }
    const uint32_t id = accel_.add_instance(prototype, world_from_instance);
    if (instances_.size() <= id) instances_.resize(id + 1);
    instances_[id] = {prototype, world_from_instance, world_from_instance.inverse()};
    // Keep geometries_ indexable by every top-level id.
    if (geometries_.size() <= id) geometries_.resize(id + 1);
    for (const auto& g : prototypes_[size_t(prototype)])
        if (g.mesh) instanced_triangles_ += g.mesh->triangle_count();
}

const Material* Scene::add_material(MaterialPtr m) {
    materials_.push_back(std::move(m));
    return materials_.back().get();
}

void Scene::add_light(LightPtr light) {
    all_lights_.push_back(light.get());
    lights_.push_back(std::move(light));
}

void Scene::add_after_commit(std::function<void()> f) { pending_distant_.push_back(std::move(f)); }

void Scene::add_infinite_light(std::shared_ptr<const InfiniteLight> light) {
    infinite_.push_back(std::move(light));
}

void Scene::set_camera(const CameraParams& params) {
    camera_ = std::make_unique<ProjectiveCamera>(params);
}

const Medium* Scene::add_medium(MediumPtr m) {
    media_.push_back(std::move(m));
    return media_.back().get();
}

void Scene::set_current_media(const MediumInterface& mi) {
    if (!mi.is_transition()) {
        current_media_ = nullptr;
        return;
    }
    has_media_ = true;
    if (!current_media_ || current_media_->inside != mi.inside ||
        current_media_->outside != mi.outside) {
        media_interfaces_.push_back(std::make_unique<MediumInterface>(mi));
        current_media_ = media_interfaces_.back().get();
    }
}

void Scene::commit() {
    if (camera_medium_) has_media_ = true;
    if (!camera_) throw std::logic_error("Scene::commit without a camera");
    accel_.commit();
    Vec3f lo, hi;
    accel_.bounds(lo, hi);
    if (lo.x <= hi.x) {
        center_ = (lo + hi) * 0.5f;
        radius_ = length(hi - lo) * 0.5f;
    }
    for (auto& d : pending_distant_) d();
    light_sampler_ = std::make_unique<PowerLightSampler>(all_lights_);
}

bool Scene::intersect(const Ray& ray, SurfaceHit& hit) const {
    RayHit rh;
    if (!accel_.intersect(ray, rh)) return false;
    if (rh.inst_id != ~0u) {
        // Shade in instance space, then move the point, normals and tangent to world space
        // (normals by the inverse transpose: they stay outward under mirroring transforms).
        const Instance& inst = instances_[rh.inst_id];
        const Geometry& g = prototypes_[size_t(inst.prototype)][rh.geom_id];
        hit.t = rh.t;
        hit.geom_id = rh.geom_id;
        hit.prim_id = rh.prim_id;
        hit.material = g.material;
        hit.shape_name = &g.name;
        hit.light = nullptr;
        hit.media = g.media;
        SurfacePoint sp;
        if (g.mesh) {
            sp = mesh_hit(*g.mesh, rh.prim_id, rh.u, rh.v, full_derivatives(*camera_, g.material),
                          g.material);
        } else {
            const Vec3f o = inst.instance_from_world.point(ray.o);
            const Vec3f d = inst.instance_from_world.vector(ray.d);
            // dpdv, dndu, dndv only for bump and normal maps and texture footprints (they
            // cost a hit on a quadric).
            sp = full_derivatives(*camera_, g.material)
                     ? g.shape->surface_at(o, d, rh.t)
                     : g.shape->surface_at_without_derivatives(o, d, rh.t);
        }
        hit.sp.p = inst.world_from_instance.point(sp.p);
        hit.sp.ng = normalize(inst.world_from_instance.normal(sp.ng));
        hit.sp.ns = normalize(inst.world_from_instance.normal(sp.ns));
        hit.sp.dpdu = inst.world_from_instance.vector(sp.dpdu);  // a tangent: as a vector
        hit.sp.dpdv = inst.world_from_instance.vector(sp.dpdv);
        hit.sp.dndu = inst.world_from_instance.normal(sp.dndu);  // as pbrt-v4: as normals
        hit.sp.dndv = inst.world_from_instance.normal(sp.dndv);
        hit.sp.tangents = sp.tangents;
        hit.sp.uv = sp.uv;
        return true;
    }
    const Geometry& g = geometries_[rh.geom_id];
    hit.t = rh.t;
    hit.geom_id = rh.geom_id;
    hit.prim_id = rh.prim_id;
    hit.material = g.material;
    hit.shape_name = &g.name;
    hit.media = g.media;
    if (g.curves) {
        hit.sp = g.curves->surface_at(rh.prim_id, rh.u, rh.v, ray.o, ray.d, rh.t);
        hit.light = nullptr;
    } else if (g.mesh) {
        hit.sp = mesh_hit(*g.mesh, rh.prim_id, rh.u, rh.v, full_derivatives(*camera_, g.material),
                          g.material);
        hit.light = g.lights.empty() ? nullptr : g.lights[rh.prim_id];
    } else {
        hit.sp = full_derivatives(*camera_, g.material)
                     ? g.shape->surface_at(ray.o, ray.d, rh.t)
                     : g.shape->surface_at_without_derivatives(ray.o, ray.d, rh.t);
        hit.light = g.lights.empty() ? nullptr : g.lights[0];
    }
    return true;
}

bool Scene::unoccluded(const Vec3f& a, const Vec3f& ng_a, const LightSample& ls) const {
    if (!ls.at_infinity) return unoccluded(a, ng_a, ls.p_light);
    Ray r;
    r.o = offset_ray_origin(a, ng_a, ls.wi);
    r.d = ls.wi;
    return !accel_.occluded(r);
}

bool Scene::unoccluded(const Vec3f& a, const Vec3f& ng_a, const Vec3f& b) const {
    Ray r;
    const Vec3f dir0 = b - a;
    r.o = offset_ray_origin(a, ng_a, dir0);
    r.d = b - r.o;
    r.tmin = 0;
    r.tmax = 1 - 1e-4f;  // stop short of the light's surface
    return !accel_.occluded(r);
}

}  // namespace tessera
