// World-space triangle meshes: construction from scene data, surface points, area sampling.
#include "geometry/triangle_mesh.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tessera {

TriangleMesh make_triangle_mesh(const Transform& object_to_world, bool reverse_orientation,
                                const std::vector<Vec3f>& p, const std::vector<int>& indices,
                                const std::vector<Vec3f>& n, const std::vector<Vec2f>& uv) {
    if (indices.size() % 3 != 0)
        throw std::invalid_argument("number of indices (" + std::to_string(indices.size()) +
                                    ") is not a multiple of 3");
    if (!n.empty() && n.size() != p.size())
        throw std::invalid_argument("N has " + std::to_string(n.size()) + " entries but P has " +
                                    std::to_string(p.size()));
    if (!uv.empty() && uv.size() != p.size())
        throw std::invalid_argument("uv has " + std::to_string(uv.size()) + " entries but P has " +
                                    std::to_string(p.size()));
    TriangleMesh m;
    m.indices.reserve(indices.size());
    for (int i : indices) {
        if (i < 0 || size_t(i) >= p.size())
            throw std::invalid_argument("vertex index " + std::to_string(i) + " out of range [0, " +
                                        std::to_string(p.size()) + ")");
        m.indices.push_back(uint32_t(i));
    }
    m.p.reserve(p.size());
    for (const auto& v : p) m.p.push_back(object_to_world.point(v));
    // Shading normals: transformed as normals (which already accounts for a mirroring
    // transform) and reversed by ReverseOrientation only — pbrt-v4's TriangleMesh. The
    // geometric normal (from the winding) is the one a handedness swap flips.
    for (const auto& v : n) {
        const Vec3f w = object_to_world.normal(v);
        const float l = length(w);
        const Vec3f u = l > 0 ? w / l : Vec3f{0, 0, 1};
        m.n.push_back(reverse_orientation ? -u : u);
    }
    m.uv = uv;
    m.flip_normals = reverse_orientation != object_to_world.swaps_handedness();
    return m;
}

float TriangleMesh::triangle_area(uint32_t tri) const {
    const Vec3f& p0 = p[indices[3 * tri]];
    const Vec3f& p1 = p[indices[3 * tri + 1]];
    const Vec3f& p2 = p[indices[3 * tri + 2]];
    return 0.5f * length(cross(p1 - p0, p2 - p0));
}

void TriangleMesh::triangle_derivatives(uint32_t tri, Vec3f& dpdu, Vec3f& dpdv) const {
    const uint32_t i0 = indices[3 * tri], i1 = indices[3 * tri + 1], i2 = indices[3 * tri + 2];
    const Vec3f dp02 = p[i0] - p[i2], dp12 = p[i1] - p[i2];
    if (!uv.empty()) {
        // pbrt-v4: solve dp02 = duv02.x·∂p/∂u + duv02.y·∂p/∂v (and the same for 12).
        const Vec2f duv02 = uv[i0] - uv[i2], duv12 = uv[i1] - uv[i2];
        const float det = duv02.x * duv12.y - duv02.y * duv12.x;
        if (std::abs(det) >= 1e-9f) {
            dpdu = (dp02 * duv12.y - dp12 * duv02.y) / det;
            dpdv = (dp12 * duv02.x - dp02 * duv12.x) / det;
            if (length_squared(cross(dpdu, dpdv)) > 0) return;
        }
    } else if (length_squared(cross(dp02, dp12)) > 0) {
        // What the solve gives for pbrt's default uvs (0,0), (1,0), (1,1).
        dpdu = p[i1] - p[i0];
        dpdv = p[i2] - p[i1];
        return;
    }
    // Degenerate uv or triangle: pbrt-v4's coordinate system about cross(p2 − p0, p1 − p0).
    const Vec3f n = cross(p[i2] - p[i0], p[i1] - p[i0]);
    if (!(length_squared(n) > 0)) {
        dpdu = {1, 0, 0};
        dpdv = {0, 1, 0};
        return;
    }
    const Frame f = Frame::from_normal(normalize(n));
    dpdu = f.s;
    dpdv = f.t;
}

Vec3f TriangleMesh::triangle_dpdu(uint32_t tri) const {
    Vec3f dpdu, dpdv;
    triangle_derivatives(tri, dpdu, dpdv);
    return dpdu;
}

void TriangleMesh::normal_derivatives(uint32_t tri, Vec3f& dndu, Vec3f& dndv) const {
    dndu = dndv = {0, 0, 0};
    if (n.empty()) return;
    const uint32_t i0 = indices[3 * tri], i1 = indices[3 * tri + 1], i2 = indices[3 * tri + 2];
    // The same solve as for ∂p/∂u, ∂p/∂v, on the vertex normals (pbrt-v4).
    const Vec2f uv0 = uv.empty() ? Vec2f{0, 0} : uv[i0], uv1 = uv.empty() ? Vec2f{1, 0} : uv[i1],
                uv2 = uv.empty() ? Vec2f{1, 1} : uv[i2];
    const Vec2f duv02 = uv0 - uv2, duv12 = uv1 - uv2;
    const float det = duv02.x * duv12.y - duv02.y * duv12.x;
    if (std::abs(det) < 1e-9f) {
        // pbrt-v4's fallback: an (unnormalised) coordinate system about the normals' variation.
        const Vec3f dn = cross(n[i2] - n[i0], n[i1] - n[i0]);
        if (length_squared(dn) == 0) return;
        const Frame f = Frame::from_normal(dn);
        dndu = f.s;
        dndv = f.t;
        return;
    }
    const Vec3f dn1 = n[i0] - n[i2], dn2 = n[i1] - n[i2];
    dndu = (dn1 * duv12.y - dn2 * duv02.y) / det;
    dndv = (dn2 * duv02.x - dn1 * duv12.x) / det;
}

SurfacePoint TriangleMesh::point_at(uint32_t tri, float b1, float b2) const {
    const uint32_t i0 = indices[3 * tri], i1 = indices[3 * tri + 1], i2 = indices[3 * tri + 2];
    const float b0 = 1 - b1 - b2;
    SurfacePoint sp;
    sp.p = p[i0] * b0 + p[i1] * b1 + p[i2] * b2;
    Vec3f ng = normalize(cross(p[i1] - p[i0], p[i2] - p[i0]));
    if (!n.empty()) {
        Vec3f ns = n[i0] * b0 + n[i1] * b1 + n[i2] * b2;
        const float l = length(ns);
        ns = l > 0 ? ns / l : (flip_normals ? -ng : ng);
        ng = face_forward(ng, ns);
        sp.ns = ns;
        sp.tangents = ShadingTangents::kProjected;
    } else {
        if (flip_normals) ng = -ng;
        sp.ns = ng;
    }
    sp.ng = ng;
    if (!uv.empty()) {
        sp.uv = uv[i0] * b0 + uv[i1] * b1 + uv[i2] * b2;
    } else {
        sp.uv = {b1 + b2, b2};  // pbrt-v4's default uvs (0,0), (1,0), (1,1)
    }
    return sp;
}

SurfacePoint TriangleMesh::surface_at(uint32_t tri, float b1, float b2) const {
    SurfacePoint sp = point_at(tri, b1, b2);
    if (!n.empty()) normal_derivatives(tri, sp.dndu, sp.dndv);
    triangle_derivatives(tri, sp.dpdu, sp.dpdv);
    return sp;
}

ShapeSample TriangleShape::sample_area(float u0, float u1) const {
    const float su = std::sqrt(u0);
    const float b1 = 1 - su, b2 = u1 * su;
    ShapeSample s;
    s.sp = mesh_->point_at(tri_, b1, b2);  // a light sample needs no derivatives
    s.pdf = 1 / area();
    return s;
}

}  // namespace tessera
