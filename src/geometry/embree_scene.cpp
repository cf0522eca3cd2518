// Embree 3 device/scene lifecycle (device → geometry → commit → attach → release → commit scene),
// the user-geometry callbacks that route analytic shapes to our own intersectors, and the alpha
// cut-out filters (triangle filters; masked analytic intersectors that skip rejected hits).
#include "geometry/embree_scene.h"

#include <embree3/rtcore.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <string>

namespace tessera {

namespace {

void error_callback(void*, RTCError code, const char* message) {
    // Embree calls this synchronously from the failing API call: throwing here propagates the
    // error out of that call as our exception.
    throw EmbreeError(std::string("Embree error ") + std::to_string(int(code)) + ": " +
                      (message ? message : "(no message)"));
}

void write_bounds(const AnalyticShape& shape, RTCBounds* b) {
    Vec3f lo, hi;
    shape.bounds(lo, hi);
    b->lower_x = lo.x;
    b->lower_y = lo.y;
    b->lower_z = lo.z;
    b->upper_x = hi.x;
    b->upper_y = hi.y;
    b->upper_z = hi.z;
}

void bounds_callback(const RTCBoundsFunctionArguments* args) {
    write_bounds(*static_cast<const AnalyticShape*>(args->geometryUserPtr), args->bounds_o);
}

/// Records a user-geometry hit at t (our shapes compute their own surface point later, so u, v
/// and Ng are placeholders).
void store_user_hit(const RTCIntersectFunctionNArguments& args, RTCRayHit& rh, float t) {
    rh.ray.tfar = t;
    rh.hit.u = rh.hit.v = 0;
    rh.hit.Ng_x = rh.hit.Ng_y = 0;
    rh.hit.Ng_z = 1;
    rh.hit.primID = args.primID;
    rh.hit.geomID = args.geomID;
    rh.hit.instID[0] = args.context->instID[0];
}

void intersect_callback(const RTCIntersectFunctionNArguments* args) {
    if (!args->valid[0]) return;
    const auto* shape = static_cast<const AnalyticShape*>(args->geometryUserPtr);
    auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);  // N == 1: rtcIntersect1 only
    const Vec3f o{rh->ray.org_x, rh->ray.org_y, rh->ray.org_z};
    const Vec3f d{rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z};
    float t;
    if (!shape->intersect(o, d, rh->ray.tnear, rh->ray.tfar, t)) return;
    store_user_hit(*args, *rh, t);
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

// --- alpha cut-outs -------------------------------------------------------------------------

/// User data of a masked geometry (owned by EmbreeScene::Impl).
struct MaskedMesh {
    const TriangleMesh* mesh;
    const AlphaMask* alpha;
};
struct MaskedShape {
    const AnalyticShape* shape;
    const AlphaMask* alpha;
};

/// Intersection and occlusion filter of a masked triangle mesh: evaluates α at the hit's surface
/// point (barycentrics → the mesh's uv, pbrt-v4's default uv without one) and rejects the hit
/// unless the mask accepts it. Embree may report one hit more than once (spatial splits, edges):
/// the decision is a pure function of (ray, t), so the reports agree.
void mesh_filter(const RTCFilterFunctionNArguments* args) {
    const auto* mm = static_cast<const MaskedMesh*>(args->geometryUserPtr);
    const unsigned n = args->N;
    for (unsigned i = 0; i < n; ++i) {
        if (args->valid[i] != -1) continue;
        RTCRayN* ray = args->ray;
        RTCHitN* hit = args->hit;
        float a = mm->alpha->constant();
        if (!mm->alpha->is_constant())
            a = mm->alpha->eval(mm->mesh->surface_at(RTCHitN_primID(hit, n, i),
                                                     RTCHitN_u(hit, n, i), RTCHitN_v(hit, n, i)));
        const Vec3f o{RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i), RTCRayN_org_z(ray, n, i)};
        const Vec3f d{RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i), RTCRayN_dir_z(ray, n, i)};
        if (!AlphaMask::accepts_hit(a, o, d, RTCRayN_tfar(ray, n, i))) args->valid[i] = 0;
    }
}

/// Most surfaces a ray may cross on one analytic shape (quadrics and bilinear patches: 2); a
/// bound so that a misbehaving intersector cannot loop.
constexpr int kMaxShapeCrossings = 8;

/// Nearest hit in (tmin, tmax) that the shape's mask accepts: a rejected hit lets the ray go on
/// to the shape's next crossing (a sphere's far side).
bool masked_shape_hit(const MaskedShape& ms, const Vec3f& o, const Vec3f& d, float tmin, float tmax,
                      float& t) {
    float lo = tmin;
    for (int k = 0; k < kMaxShapeCrossings; ++k) {
        if (!ms.shape->intersect(o, d, lo, tmax, t)) return false;
        const float a = ms.alpha->is_constant() ? ms.alpha->constant()
                                                : ms.alpha->eval(ms.shape->surface_at(o, d, t));
        if (AlphaMask::accepts_hit(a, o, d, t)) return true;
        lo = std::nextafter(t, kInfinity);  // strictly past the rejected crossing
    }
    return false;
}

void masked_bounds_callback(const RTCBoundsFunctionArguments* args) {
    write_bounds(*static_cast<const MaskedShape*>(args->geometryUserPtr)->shape, args->bounds_o);
}

void masked_intersect_callback(const RTCIntersectFunctionNArguments* args) {
    if (!args->valid[0]) return;
    const auto* ms = static_cast<const MaskedShape*>(args->geometryUserPtr);
    auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);  // N == 1: rtcIntersect1 only
    const Vec3f o{rh->ray.org_x, rh->ray.org_y, rh->ray.org_z};
    const Vec3f d{rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z};
    float t;
    if (!masked_shape_hit(*ms, o, d, rh->ray.tnear, rh->ray.tfar, t)) return;
    store_user_hit(*args, *rh, t);
}

void masked_occluded_callback(const RTCOccludedFunctionNArguments* args) {
    if (!args->valid[0]) return;
    const auto* ms = static_cast<const MaskedShape*>(args->geometryUserPtr);
    auto* ray = reinterpret_cast<RTCRay*>(args->ray);
    const Vec3f o{ray->org_x, ray->org_y, ray->org_z};
    const Vec3f d{ray->dir_x, ray->dir_y, ray->dir_z};
    float t;
    if (masked_shape_hit(*ms, o, d, ray->tnear, ray->tfar, t)) ray->tfar = -kInfinity;
}

// --- curves -----------------------------------------------------------------------------------

/// Intersection and occlusion filter of a curve set: a ray whose origin lies inside the curve's
/// tube at the candidate hit started on that curve (a spawned ray); the hit is dropped.
void curve_filter(const RTCFilterFunctionNArguments* args) {
    const auto* curves = static_cast<const CurveSet*>(args->geometryUserPtr);
    const unsigned n = args->N;
    for (unsigned i = 0; i < n; ++i) {
        if (args->valid[i] != -1) continue;
        RTCRayN* ray = args->ray;
        RTCHitN* hit = args->hit;
        const Vec3f o{RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i), RTCRayN_org_z(ray, n, i)};
        if (curves->origin_inside(RTCHitN_primID(hit, n, i), RTCHitN_u(hit, n, i), o))
            args->valid[i] = 0;
    }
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
    std::vector<std::unique_ptr<MaskedMesh>> masked_meshes;
    std::vector<std::unique_ptr<MaskedShape>> masked_shapes;
    RTCScene target(int prototype) const {
        return prototype < 0 ? scene : prototypes.at(size_t(prototype));
    }
};

EmbreeScene::EmbreeScene() : impl_(std::make_unique<Impl>()) {
    // Embree picks its kernels by the CPU it runs on, and its SSE, AVX2 and AVX-512 kernels round
    // differently (measured: the Cornell box CI render hashes bafe2c… with isa=sse4.2 and b445dd…
    // with avx2 on the same machine, and the references recorded on an AVX-512 machine hash
    // 5a82be…). Capping the ISA at AVX2 makes every render bit-identical on every x86-64 CPU
    // that has AVX2 (all current servers and desktops, AVX-512 ones included); a CPU without it
    // gets Embree's older kernels and, for meshes, other last bits.
    impl_->device = rtcNewDevice("max_isa=avx2");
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

uint32_t EmbreeScene::add_mesh(const TriangleMesh& mesh, int prototype, const AlphaMask* alpha) {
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
    if (alpha) {
        if (!rtcGetDeviceProperty(impl_->device, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED)) {
            rtcReleaseGeometry(g);
            throw EmbreeError("Embree lacks filter functions, which alpha cut-outs need");
        }
        impl_->masked_meshes.push_back(std::make_unique<MaskedMesh>(MaskedMesh{&mesh, alpha}));
        rtcSetGeometryUserData(g, impl_->masked_meshes.back().get());
        rtcSetGeometryIntersectFilterFunction(g, mesh_filter);
        rtcSetGeometryOccludedFilterFunction(g, mesh_filter);
    }
    rtcCommitGeometry(g);
    const uint32_t id = rtcAttachGeometry(impl_->target(prototype), g);
    rtcReleaseGeometry(g);
    return id;
}

uint32_t EmbreeScene::add_analytic(const AnalyticShape* shape, int prototype,
                                   const AlphaMask* alpha) {
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, 1);
    // The user data is the shape, or its masked wrapper (with the mask-aware callbacks).
    if (alpha) {
        impl_->masked_shapes.push_back(std::make_unique<MaskedShape>(MaskedShape{shape, alpha}));
        rtcSetGeometryUserData(g, impl_->masked_shapes.back().get());
        rtcSetGeometryBoundsFunction(g, masked_bounds_callback, nullptr);
        rtcSetGeometryIntersectFunction(g, masked_intersect_callback);
        rtcSetGeometryOccludedFunction(g, masked_occluded_callback);
    } else {
        rtcSetGeometryUserData(g, const_cast<AnalyticShape*>(shape));
        rtcSetGeometryBoundsFunction(g, bounds_callback, nullptr);
        rtcSetGeometryIntersectFunction(g, intersect_callback);
        rtcSetGeometryOccludedFunction(g, occluded_callback);
    }
    rtcCommitGeometry(g);
    const uint32_t id = rtcAttachGeometry(impl_->target(prototype), g);
    rtcReleaseGeometry(g);
    return id;
}

uint32_t EmbreeScene::add_curves(const CurveSet& curves, int prototype) {
    if (!rtcGetDeviceProperty(impl_->device, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED))
        throw EmbreeError("Embree lacks filter functions, which curves need");
    const RTCGeometryType type = curves.geometry == CurveGeometry::kRound
                                     ? RTC_GEOMETRY_TYPE_ROUND_BEZIER_CURVE
                                 : curves.geometry == CurveGeometry::kNormalOriented
                                     ? RTC_GEOMETRY_TYPE_NORMAL_ORIENTED_BEZIER_CURVE
                                     : RTC_GEOMETRY_TYPE_FLAT_BEZIER_CURVE;
    RTCGeometry g = rtcNewGeometry(impl_->device, type);
    const size_t nv = curves.cp.size();
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT4, 4 * sizeof(float), nv));
    for (size_t i = 0; i < nv; ++i) {
        v[4 * i] = curves.cp[i].x;
        v[4 * i + 1] = curves.cp[i].y;
        v[4 * i + 2] = curves.cp[i].z;
        v[4 * i + 3] = curves.radius[i];
    }
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(uint32_t), curves.segment_count()));
    for (size_t s = 0; s < curves.segment_count(); ++s) idx[s] = uint32_t(4 * s);
    if (curves.geometry == CurveGeometry::kNormalOriented) {
        auto* nb = static_cast<float*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_NORMAL, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
        for (size_t i = 0; i < nv; ++i) {
            nb[3 * i] = curves.normal[i].x;
            nb[3 * i + 1] = curves.normal[i].y;
            nb[3 * i + 2] = curves.normal[i].z;
        }
    }
    // Flat curves are drawn as ray-facing quads along each segment: 16 per segment keeps the
    // centre line within ~1/2000 of a segment's bend of the true curve (Embree's default is 4).
    if (curves.geometry != CurveGeometry::kRound) rtcSetGeometryTessellationRate(g, 16.0f);
    rtcSetGeometryUserData(g, const_cast<CurveSet*>(&curves));
    rtcSetGeometryIntersectFilterFunction(g, curve_filter);
    rtcSetGeometryOccludedFilterFunction(g, curve_filter);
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

// ---- the benchmark's ray log ----

namespace {
std::atomic<RayLog*> g_ray_log{nullptr};
}  // namespace

struct RayLog::Impl {
    std::mutex mutex;
    std::vector<std::unique_ptr<std::vector<Entry>>> buffers;  // one per recording thread
    uint64_t generation = 0;  // tells a thread that its cached buffer belongs to another log
};

namespace {
std::atomic<uint64_t> g_log_generation{0};
}  // namespace

RayLog::RayLog() : impl_(std::make_unique<Impl>()) { impl_->generation = ++g_log_generation; }
RayLog::~RayLog() = default;

void RayLog::record(const Ray& ray, bool shadow) {
    thread_local std::vector<Entry>* buffer = nullptr;
    thread_local uint64_t buffer_generation = 0;
    if (buffer_generation != impl_->generation) {
        std::lock_guard<std::mutex> lock(impl_->mutex);
        impl_->buffers.push_back(std::make_unique<std::vector<Entry>>());
        buffer = impl_->buffers.back().get();
        buffer_generation = impl_->generation;
    }
    buffer->push_back(Entry{ray, shadow});
}

std::vector<RayLog::Entry> RayLog::take() {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    std::vector<Entry> all;
    for (auto& b : impl_->buffers) all.insert(all.end(), b->begin(), b->end());
    impl_->buffers.clear();
    impl_->generation = ++g_log_generation;  // threads start new buffers after a take
    return all;
}

void EmbreeScene::set_ray_log(RayLog* log) { g_ray_log.store(log, std::memory_order_release); }

uint64_t EmbreeScene::trace_raw(const RayLog::Entry* rays, size_t count) const {
    uint64_t hits = 0;
    for (size_t i = 0; i < count; ++i) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        if (rays[i].shadow) {
            RTCRay ray = to_rtc(rays[i].ray);
            rtcOccluded1(impl_->scene, &ctx, &ray);
            hits += ray.tfar < 0;
        } else {
            RTCRayHit rh{};
            rh.ray = to_rtc(rays[i].ray);
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(impl_->scene, &ctx, &rh);
            hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
    }
    return hits;
}

bool EmbreeScene::intersect(const Ray& r, RayHit& hit) const {
    if (RayLog* log = g_ray_log.load(std::memory_order_relaxed)) [[unlikely]]
        log->record(r, false);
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
    if (RayLog* log = g_ray_log.load(std::memory_order_relaxed)) [[unlikely]]
        log->record(r, true);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray = to_rtc(r);
    rtcOccluded1(impl_->scene, &ctx, &ray);
    return ray.tfar < 0;
}

}  // namespace tessera
