// PLY meshes read by our own strict reader (ASCII and binary PLY 1.0, everything pbrt-v4 reads)
// into plain object-space arrays: triangles stay triangles, quads become bilinear patches.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/math.h"

namespace tessera {

/// An object-space mesh as a file describes it: positions, optional per-vertex normals and uv
/// (each empty or one per position), triangles and quads.
struct MeshData {
    std::vector<Vec3f> p, n;
    std::vector<Vec2f> uv;
    std::vector<int> indices;  ///< 3 per triangle, in the file's vertex order
    /// 4 per quad in pbrt's bilinear-patch corner order p00 p10 p01 p11: the file's face
    /// (a, b, c, d) becomes (a, b, d, c), so p00 = a, p10 = b, p11 = c, p01 = d and the patch's
    /// boundary runs a → b → c → d as the face's does (pbrt-v4 makes the same patch).
    std::vector<int> quads;
    /// The file's per-face "face_indices" (empty when it has none): first one per triangle (in
    /// the order of `indices`), then one per quad (in the order of `quads`). pbrt-v4 uses them
    /// for per-face texture lookups; Tessera reads them but nothing uses them yet.
    std::vector<int> face_indices;
};

/// Reads a PLY file: format ascii, binary_little_endian or binary_big_endian 1.0; header lines
/// ending in \n or \r\n, "comment" and "obj_info" lines; data starting right after the
/// end_header line's newline. Scalar types char/int8, uchar/uint8, short/int16, ushort/uint16,
/// int/int32, uint/uint32, float/float32, double/float64; lists with any integer count and
/// index type; properties in any order; other properties and elements are skipped.
/// Element "vertex": x y z (required, any scalar type), nx ny nz (used when all three exist),
/// uv from the first complete pair of u v, s t, texture_u texture_v, texture_s texture_t.
/// Element "face": list "vertex_indices" (or "vertex_index"); optional integer "face_indices".
/// A face of 3 vertices is a triangle, of 4 a quad (see MeshData::quads); any other size is an
/// error (pbrt-v4 skips such faces with a warning). Vertex order and values are the file's (no
/// merging, no post-processing).
/// Throws std::runtime_error starting with the quoted path and naming the header line, or the
/// element, entry and property (ASCII: also the line), for: a missing or unreadable file, a bad
/// header, an unsupported format or version, missing x/y/z or vertex indices, no vertices or
/// no faces, truncated data (counts are checked against the file size before anything is
/// allocated), a malformed or out-of-range ASCII value, a negative list count, a vertex index
/// out of range. Thread-safe.
MeshData load_ply(const std::string& path);

/// load_ply on bytes already in memory; `name` stands for the path in error messages.
MeshData parse_ply(std::string_view bytes, const std::string& name);

/// Replaces each quad (a, b, c, d) of the file by the triangles (a, b, c) and (a, c, d), appended
/// after the triangles (what pbrt-v4 does when it needs triangles only); face_indices keep
/// their pairing (one per resulting triangle). For consumers without bilinear patches.
void triangulate_quads(MeshData& mesh);

}  // namespace tessera
