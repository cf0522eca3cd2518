// PLY meshes (ASCII and binary) read through Assimp into plain object-space arrays, with
// polygons fan-triangulated and vertices kept exactly as the file lists them.
#pragma once

#include <string>
#include <vector>

#include "core/math.h"

namespace tessera {

/// An object-space triangle mesh as a file describes it: positions, optional per-vertex normals
/// and uv (each empty or one per position), and 3 indices per triangle.
struct MeshData {
    std::vector<Vec3f> p, n;
    std::vector<Vec2f> uv;
    std::vector<int> indices;
};

/// Reads a PLY file (ASCII, binary little- or big-endian). Vertex order and positions are the
/// file's (no merging, no post-processing); a face of k >= 3 vertices (v0 … vk−1) becomes the fan
/// (v0, vi, vi+1), which for quads is pbrt-v4's split. Normals are taken only when the file has
/// nx/ny/nz, uv only when it has u/v (or s/t, texture_u/texture_v, texture_s/texture_t).
/// Throws std::runtime_error naming `path` and the reason: missing or unreadable file, not a
/// mesh, no faces, a face with fewer than 3 vertices, an index out of range.
/// Thread-safe (each call owns its importer).
MeshData load_ply(const std::string& path);

}  // namespace tessera
