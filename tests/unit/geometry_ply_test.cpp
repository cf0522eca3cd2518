// PLY loading (ASCII, binary LE/BE, polygons, duplicates, errors, the Stanford bunny) and the
// plymesh directive's path resolution and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "geometry/ply_mesh.h"
#include "scene/shape_factory.h"

using namespace tessera;

namespace {

const std::string kData = std::string(TESSERA_SOURCE_DIR) + "/tests/unit/data/ply/";

Param string_param(const std::string& name, const std::string& value, const std::string& file) {
    Param p;
    p.type = p.declared_type = "string";
    p.name = name;
    p.strings = {value};
    p.loc = {file, 3, 7};
    return p;
}

std::string error_of(const std::string& path) {
    try {
        load_ply(path);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(PlyMesh, AsciiPolygonIsFanTriangulatedWithExactVertices) {
    const MeshData m = load_ply(kData + "quad_ascii.ply");
    ASSERT_EQ(m.p.size(), 5u);  // the duplicate of vertex 3 is kept
    EXPECT_EQ(m.p[2], (Vec3f{1, 1, 0.5f}));
    EXPECT_EQ(m.p[3], (Vec3f{0, 1, 0.5f}));
    EXPECT_EQ(m.p[4], (Vec3f{0, 1, 0.5f}));
    const std::vector<int> expected{0, 1, 2, 0, 2, 3, 3, 2, 4};
    EXPECT_EQ(m.indices, expected);
    EXPECT_TRUE(m.n.empty());  // the file has no normals: none are invented
    ASSERT_EQ(m.uv.size(), 5u);
    EXPECT_EQ(m.uv[4].x, 0.25f);
    EXPECT_EQ(m.uv[4].y, 0.75f);  // not flipped
}

TEST(PlyMesh, BinaryLittleEndianWithNormalsAndST) {
    const MeshData m = load_ply(kData + "quad_binary_le.ply");
    ASSERT_EQ(m.p.size(), 4u);
    EXPECT_EQ(m.p[0], (Vec3f{0.1f, 0.2f, 0.3f}));
    EXPECT_EQ(m.p[2], (Vec3f{2.5f, 3.25f, 0.3f}));
    const std::vector<int> expected{0, 1, 2, 0, 2, 3};
    EXPECT_EQ(m.indices, expected);
    ASSERT_EQ(m.n.size(), 4u);
    EXPECT_EQ(m.n[1], (Vec3f{0, 0, 1}));
    ASSERT_EQ(m.uv.size(), 4u);
    EXPECT_EQ(m.uv[2].x, 1.0f);
    EXPECT_EQ(m.uv[2].y, 1.0f);
}

TEST(PlyMesh, BinaryBigEndianPentagonWithDoubles) {
    const MeshData m = load_ply(kData + "pentagon_binary_be.ply");
    ASSERT_EQ(m.p.size(), 5u);
    for (int k = 0; k < 5; ++k) {
        const double a = 2 * M_PI * k / 5;
        EXPECT_FLOAT_EQ(m.p[k].x, float(std::cos(a))) << k;
        EXPECT_FLOAT_EQ(m.p[k].y, float(std::sin(a))) << k;
        EXPECT_EQ(m.p[k].z, -1.5f);
    }
    const std::vector<int> expected{0, 1, 2, 0, 2, 3, 0, 3, 4};
    EXPECT_EQ(m.indices, expected);
    EXPECT_TRUE(m.n.empty());
    EXPECT_TRUE(m.uv.empty());
}

TEST(PlyMesh, StanfordBunnyCounts) {
    const MeshData m =
        load_ply(std::string(TESSERA_SOURCE_DIR) + "/data/meshes/stanford_bunny/bun_zipper.ply");
    EXPECT_EQ(m.p.size(), 35947u);
    EXPECT_EQ(m.indices.size(), 3u * 69451u);
    // First vertex and first face as the file lists them.
    EXPECT_EQ(m.p[0], (Vec3f{-0.0378297f, 0.12794f, 0.00447467f}));
    EXPECT_EQ(m.indices[0], 21216);
    EXPECT_EQ(m.indices[1], 21215);
    EXPECT_EQ(m.indices[2], 20399);
    EXPECT_TRUE(m.n.empty());
}

TEST(PlyMesh, MissingFileNamesPathAndReason) {
    const std::string msg = error_of(kData + "does_not_exist.ply");
    EXPECT_NE(msg.find("does_not_exist.ply"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;
}

TEST(PlyMesh, InvalidFileIsAnError) {
    const std::string msg = error_of(kData + "not_a_ply.ply");
    EXPECT_NE(msg.find("not_a_ply.ply"), std::string::npos) << msg;
    EXPECT_NE(msg.find("magic"), std::string::npos) << msg;  // Assimp's reason is passed on
}

TEST(PlyMesh, IndexOutOfRangeIsAnError) {
    const std::string msg = error_of(kData + "bad_index.ply");
    EXPECT_NE(msg.find("bad_index.ply"), std::string::npos) << msg;
    EXPECT_NE(msg.find("vertex 7"), std::string::npos) << msg;
}

TEST(PlyMesh, PointCloudWithoutFacesIsAnError) {
    const std::string msg = error_of(kData + "no_faces.ply");
    EXPECT_NE(msg.find("no faces"), std::string::npos) << msg;
}

TEST(PlyMeshDirective, FilenameIsRelativeToTheSceneFile) {
    ParamDict params({string_param("filename", "quad_ascii.ply", kData + "scene.pbrt")},
                     "Shape \"plymesh\"");
    const MeshData m = load_plymesh(params, FileLoc{kData + "scene.pbrt", 3, 1});
    EXPECT_EQ(m.p.size(), 5u);
    EXPECT_EQ(m.indices.size(), 9u);
    EXPECT_TRUE(params.unused().empty());
}

TEST(PlyMeshDirective, MissingFileIsSceneErrorAtTheDirective) {
    ParamDict params({string_param("filename", "nope.ply", "/some/dir/scene.pbrt")},
                     "Shape \"plymesh\"");
    try {
        load_plymesh(params, FileLoc{"/some/dir/scene.pbrt", 12, 1});
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().line, 12);
        const std::string msg = e.what();
        EXPECT_NE(msg.find("/some/dir/nope.ply"), std::string::npos) << msg;
        EXPECT_NE(msg.find("Shape \"plymesh\""), std::string::npos) << msg;
    }
}

TEST(PlyMeshDirective, MissingFilenameIsAnError) {
    ParamDict params({}, "Shape \"plymesh\"");
    try {
        load_plymesh(params, FileLoc{"s.pbrt", 2, 1});
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("string filename"), std::string::npos) << e.what();
    }
}

TEST(PlyMeshDirective, DisplacementIsRejected) {
    Param d;
    d.type = d.declared_type = "texture";
    d.name = "displacement";
    d.strings = {"bumps"};
    d.loc = {"s.pbrt", 4, 9};
    ParamDict params({string_param("filename", "quad_ascii.ply", kData + "s.pbrt"), d},
                     "Shape \"plymesh\"");
    try {
        load_plymesh(params, FileLoc{"s.pbrt", 4, 1});
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().column, 9);
        EXPECT_NE(std::string(e.what()).find("texture displacement"), std::string::npos)
            << e.what();
    }
}
