// Scene assembly and ray queries that turn Embree hits into shading points.
#include "integrators/scene.h"

#include <stdexcept>

namespace tessera {

void Scene::add_mesh(TriangleMesh mesh, const Material* material, SpectrumPtr emission,
                     bool two_sided, const std::string& name,
                     const std::function<SpectrumPtr(uint32_t)>& emission_for_triangle) {
    meshes_.push_back(std::make_unique<TriangleMesh>(std::move(mesh)));
    const TriangleMesh* m = meshes_.back().get();
    Geometry g;
    g.mesh = m;
    g.material = material;
    g.name = name;
    if (emission) {
        for (uint32_t t = 0; t < m->triangle_count(); ++t) {
            light_shapes_.push_back(std::make_unique<TriangleShape>(m, t));
            auto light = std::make_shared<DiffuseAreaLight>(
                light_shapes_.back().get(), emission_for_triangle ? emission_for_triangle(t) : emission,
                two_sided);
            g.lights.push_back(light.get());
            add_light(light);
        }
    }
    triangles_ += m->triangle_count();
    const uint32_t id = accel_.add_mesh(*m);
    if (geometries_.size() <= id) geometries_.resize(id + 1);
    geometries_[id] = std::move(g);
}

void Scene::add_shape(std::unique_ptr<AnalyticShape> shape, const Material* material,
                      SpectrumPtr emission, bool two_sided, const std::string& name) {
    shapes_.push_back(std::move(shape));
    const AnalyticShape* s = shapes_.back().get();
    Geometry g;
    g.shape = s;
    g.material = material;
    g.name = name;
    if (emission) {
        auto light = std::make_shared<DiffuseAreaLight>(s, emission, two_sided);
        g.lights.push_back(light.get());
        add_light(light);
    }
    const uint32_t id = accel_.add_analytic(s);
    if (geometries_.size() <= id) geometries_.resize(id + 1);
    geometries_[id] = std::move(g);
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
    camera_ = std::make_unique<PerspectiveCamera>(params);
}

void Scene::commit() {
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
    const Geometry& g = geometries_[rh.geom_id];
    hit.t = rh.t;
    hit.geom_id = rh.geom_id;
    hit.prim_id = rh.prim_id;
    hit.material = g.material;
    hit.shape_name = &g.name;
    if (g.mesh) {
        hit.sp = g.mesh->surface_at(rh.prim_id, rh.u, rh.v);
        hit.light = g.lights.empty() ? nullptr : g.lights[rh.prim_id];
    } else {
        hit.sp = g.shape->surface_at(ray.o, ray.d, rh.t);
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
