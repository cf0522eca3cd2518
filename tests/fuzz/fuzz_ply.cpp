// Fuzz harness: PLY bytes through parse_ply and triangulate_quads; every index of the result
// must name a vertex and the per-vertex arrays must match the positions.
#include <stdexcept>
#include <string_view>
#include <typeinfo>

#include "fuzz_harnesses.h"
#include "geometry/ply_mesh.h"

namespace tessera::fuzz {

namespace {

void check_mesh(const MeshData& m) {
    const size_t nv = m.p.size();
    if (!m.n.empty() && m.n.size() != nv) fail("ply: normals do not match the positions");
    if (!m.uv.empty() && m.uv.size() != nv) fail("ply: uv do not match the positions");
    if (m.indices.size() % 3 != 0) fail("ply: triangle indices not a multiple of 3");
    if (m.quads.size() % 4 != 0) fail("ply: quad indices not a multiple of 4");
    for (const auto* v : {&m.indices, &m.quads}) {
        for (int i : *v) {
            if (i < 0 || size_t(i) >= nv) fail("ply: index out of range: " + std::to_string(i));
        }
    }
    const size_t faces = m.indices.size() / 3 + m.quads.size() / 4;
    if (!m.face_indices.empty() && m.face_indices.size() != faces)
        fail("ply: face_indices do not match the faces");
}

}  // namespace

int fuzz_ply(const uint8_t* data, size_t size) {
    try {
        MeshData m = parse_ply(std::string_view(reinterpret_cast<const char*>(data), size),
                               "fuzz.ply");
        check_mesh(m);
        triangulate_quads(m);
        check_mesh(m);
        if (!m.quads.empty()) fail("ply: quads left after triangulate_quads");
    } catch (const std::runtime_error&) {
        // the documented refusal
    } catch (const std::exception& e) {
        fail(std::string("ply: ") + typeid(e).name() + ": " + e.what());
    }
    return 0;
}

}  // namespace tessera::fuzz
