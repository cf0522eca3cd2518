// Embree 3 device/scene lifecycle (device → geometry → commit → attach → release → commit scene)
// and the user-geometry callbacks that route analytic shapes to our own intersectors.
#include "geometry/embree_scene.h"

#include <embree3/rtcore.h>

#include <string>

namespace tessera {

namespace {

void error_callback(void*, RTCError code, const char* message) {
    // Embree calls this synchronously from the failing API call: throwing here propagates the
    // error out of that call as our exception.
    throw EmbreeError(std::string("Embree error ") + std::to_string(int(code)) + ": " +
                      (message ? message : "(no message)"));
}

void bounds_callback(const RTCBoundsFunctionArguments* args) {
    const auto* shape = static_cast<const AnalyticShape*>(args->geometryUserPtr);
    Vec3f lo, hi;
    shape->bounds(lo, hi);
    RTCBounds* b = args->bounds_o;
    b->lower_x = lo.x;
    b->lower_y = lo.y;
    b->lower_z = lo.z;
    b->upper_x = hi.x;
    b->upper_y = hi.y;
    b->upper_z = hi.z;
}

void intersect_callback(const RTCIntersectFunctionNArguments* args) {
    if (!args->valid[0]) return;
    const auto* shape = static_cast<const AnalyticShape*>(args->geometryUserPtr);
    auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);  // N == 1: rtcIntersect1 only
    const Vec3f o{rh->ray.org_x, rh->ray.org_y, rh->ray.org_z};
    const Vec3f d{rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z};
    float t;
    if (!shape->intersect(o, d, rh->ray.tnear, rh->ray.tfar, t)) return;
    rh->ray.tfar = t;
    rh->hit.u = rh->hit.v = 0;
    rh->hit.Ng_x = rh->hit.Ng_y = 0;
    rh->hit.Ng_z = 1;
    rh->hit.primID = args->primID;
    rh->hit.geomID = args->geomID;
    rh->hit.instID[0] = args->context->instID[0];
}

void occluded_callback(const RTCOccludedFunctionNArguments* args) {
    if (!args->valid[0]) return;
    const auto* shape = static_cast<const AnalyticShape*>(args->geometryUserPtr);
    auto* ray = reinterpret_cast<RTCRay*>(args->ray);
    const Vec3f o{ray->org_x, ray->org_y, ray->org_z};
    const Vec3f d{ray->dir_x, ray->dir_y, ray->dir_z};
    float t;
    if (shape->intersect(o, d, ray->tnear, ray->tfar, t)) ray->tfar = -kInfinity;
}

RTCRay to_rtc(const Ray& r) {
    RTCRay ray{};
    ray.org_x = r.o.x;
    ray.org_y = r.o.y;
    ray.org_z = r.o.z;
    ray.dir_x = r.d.x;
    ray.dir_y = r.d.y;
    ray.dir_z = r.d.z;
    ray.tnear = r.tmin;
    ray.tfar = r.tmax;
    ray.mask = ~0u;
    ray.flags = 0;
    ray.time = 0;
    return ray;
}

}  // namespace

struct EmbreeScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<RTCScene> prototypes;
    RTCScene target(int prototype) const {
        return prototype < 0 ? scene : prototypes.at(size_t(prototype));
    }
};

EmbreeScene::EmbreeScene() : impl_(std::make_unique<Impl>()) {
    impl_->device = rtcNewDevice(nullptr);
    if (!impl_->device)
        throw EmbreeError("Embree error " + std::to_string(int(rtcGetDeviceError(nullptr))) +
                          ": cannot create device");
    rtcSetDeviceErrorFunction(impl_->device, error_callback, nullptr);
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
}

EmbreeScene::~EmbreeScene() {
    for (RTCScene p : impl_->prototypes) rtcReleaseScene(p);
    if (impl_->scene) rtcReleaseScene(impl_->scene);
    if (impl_->device) rtcReleaseDevice(impl_->device);
}

uint32_t EmbreeScene::add_mesh(const TriangleMesh& mesh, int prototype) {
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree-allocated buffers are padded as Embree requires for its 16-byte vertex loads.
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.p.size()));
    for (size_t i = 0; i < mesh.p.size(); ++i) {
        v[3 * i] = mesh.p[i].x;
        v[3 * i + 1] = mesh.p[i].y;
        v[3 * i + 2] = mesh.p[i].z;
    }
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), mesh.triangle_count()));
    std::copy(mesh.indices.begin(), mesh.indices.end(), idx);
    rtcCommitGeometry(g);
    const uint32_t id = rtcAttachGeometry(impl_->target(prototype), g);
    rtcReleaseGeometry(g);
    return id;
}

uint32_t EmbreeScene::add_analytic(const AnalyticShape* shape, int prototype) {
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, 1);
    rtcSetGeometryUserData(g, const_cast<AnalyticShape*>(shape));
    rtcSetGeometryBoundsFunction(g, bounds_callback, nullptr);
    rtcSetGeometryIntersectFunction(g, intersect_callback);
    rtcSetGeometryOccludedFunction(g, occluded_callback);
    rtcCommitGeometry(g);
    const uint32_t id = rtcAttachGeometry(impl_->target(prototype), g);
    rtcReleaseGeometry(g);
    return id;
}

int EmbreeScene::create_prototype() {
    RTCScene p = rtcNewScene(impl_->device);
    rtcSetSceneFlags(p, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(p, RTC_BUILD_QUALITY_HIGH);
    impl_->prototypes.push_back(p);
    return int(impl_->prototypes.size() - 1);
}

void EmbreeScene::commit_prototype(int prototype) { rtcCommitScene(impl_->target(prototype)); }

uint32_t EmbreeScene::add_instance(int prototype, const Transform& world_from_instance) {
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, impl_->target(prototype));
    rtcSetGeometryTimeStepCount(g, 1);
    float xfm[12];
    const auto& m = world_from_instance.matrix().m;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) xfm[4 * r + c] = float(m[r][c]);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, xfm);
    rtcCommitGeometry(g);
    const uint32_t id = rtcAttachGeometry(impl_->scene, g);
    rtcReleaseGeometry(g);
    return id;
}

void EmbreeScene::commit() { rtcCommitScene(impl_->scene); }

void EmbreeScene::bounds(Vec3f& lo, Vec3f& hi) const {
    RTCBounds b;
    rtcGetSceneBounds(impl_->scene, &b);
    lo = {b.lower_x, b.lower_y, b.lower_z};
    hi = {b.upper_x, b.upper_y, b.upper_z};
}

bool EmbreeScene::intersect(const Ray& r, RayHit& hit) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray = to_rtc(r);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.t = rh.ray.tfar;
    hit.geom_id = rh.hit.geomID;
    hit.prim_id = rh.hit.primID;
    hit.u = rh.hit.u;
    hit.v = rh.hit.v;
    hit.inst_id = rh.hit.instID[0] == RTC_INVALID_GEOMETRY_ID ? ~0u : rh.hit.instID[0];
    return true;
}

bool EmbreeScene::occluded(const Ray& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray = to_rtc(r);
    rtcOccluded1(impl_->scene, &ctx, &ray);
    return ray.tfar < 0;
}

}  // namespace tessera
