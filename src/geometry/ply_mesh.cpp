// PLY loading with Assimp: no post-processing steps, so Assimp's PLY importer hands over the
// vertex list in file order with faces indexing it; we triangulate and validate here.
#include "geometry/ply_mesh.h"

#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>
#include <stdexcept>

namespace tessera {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
    throw std::runtime_error("cannot load PLY mesh \"" + path + "\": " + why);
}

}  // namespace

MeshData load_ply(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail(path, "no such file");
    if (!std::filesystem::is_regular_file(path, ec)) fail(path, "not a regular file");
    Assimp::Importer importer;
    // Flags 0: no JoinIdenticalVertices, Triangulate, GenNormals, FlipUVs or handedness
    // conversion — every one of them would change what the file says.
    const aiScene* scene = importer.ReadFile(path, 0);
    if (!scene) fail(path, importer.GetErrorString());
    if (scene->mNumMeshes == 0) fail(path, "the file holds no mesh");

    MeshData out;
    bool any_normals = true, any_uv = true;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
        any_normals = any_normals && scene->mMeshes[m]->HasNormals();
        any_uv = any_uv && scene->mMeshes[m]->HasTextureCoords(0);
    }
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
        const aiMesh* mesh = scene->mMeshes[m];
        const int base = int(out.p.size());
        for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
            const aiVector3D& v = mesh->mVertices[i];
            out.p.push_back({v.x, v.y, v.z});
            if (any_normals) {
                const aiVector3D& n = mesh->mNormals[i];
                out.n.push_back({n.x, n.y, n.z});
            }
            if (any_uv) {
                const aiVector3D& t = mesh->mTextureCoords[0][i];
                out.uv.push_back({t.x, t.y});
            }
        }
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices < 3)
                fail(path, "face " + std::to_string(f) + " has " +
                               std::to_string(face.mNumIndices) + " vertices (at least 3 needed)");
            for (unsigned k = 0; k < face.mNumIndices; ++k)
                if (face.mIndices[k] >= mesh->mNumVertices)
                    fail(path, "face " + std::to_string(f) + " uses vertex " +
                                   std::to_string(face.mIndices[k]) + " of " +
                                   std::to_string(mesh->mNumVertices));
            for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {
                out.indices.push_back(base + int(face.mIndices[0]));
                out.indices.push_back(base + int(face.mIndices[k]));
                out.indices.push_back(base + int(face.mIndices[k + 1]));
            }
        }
    }
    if (out.indices.empty()) fail(path, "the mesh has no faces");
    return out;
}

}  // namespace tessera
