// World-space triangle meshes: construction from scene data, surface points, area sampling.
#include "geometry/triangle_mesh.h"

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
    for (const auto& v : n) {
        const Vec3f w = object_to_world.normal(v);
        const float l = length(w);
        m.n.push_back(l > 0 ? w / l : Vec3f{0, 0, 1});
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

SurfacePoint TriangleMesh::surface_at(uint32_t tri, float b1, float b2) const {
    const uint32_t i0 = indices[3 * tri], i1 = indices[3 * tri + 1], i2 = indices[3 * tri + 2];
    const float b0 = 1 - b1 - b2;
    SurfacePoint sp;
    sp.p = p[i0] * b0 + p[i1] * b1 + p[i2] * b2;
    Vec3f ng = normalize(cross(p[i1] - p[i0], p[i2] - p[i0]));
    if (!n.empty()) {
        Vec3f ns = n[i0] * b0 + n[i1] * b1 + n[i2] * b2;
        const float l = length(ns);
        ns = l > 0 ? ns / l : ng;
        if (flip_normals) ns = -ns;
        ng = face_forward(ng, ns);
        sp.ns = ns;
    } else {
        if (flip_normals) ng = -ng;
        sp.ns = ng;
    }
    sp.ng = ng;
    if (!uv.empty()) {
        sp.uv = uv[i0] * b0 + uv[i1] * b1 + uv[i2] * b2;
    } else {
        sp.uv = {b1, b2};  // pbrt-v4's default uvs (0,0), (1,0), (1,1) give these up to a shear
    }
    return sp;
}

ShapeSample TriangleShape::sample_area(float u0, float u1) const {
    const float su = std::sqrt(u0);
    const float b1 = 1 - su, b2 = u1 * su;
    ShapeSample s;
    s.sp = mesh_->surface_at(tri_, b1, b2);
    s.pdf = 1 / area();
    return s;
}

}  // namespace tessera
