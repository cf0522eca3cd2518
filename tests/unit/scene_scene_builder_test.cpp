// Scene builder behaviour that no single factory sees: warnings reported once per scene.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "scene/parser.h"
#include "scene/scene_builder.h"

using namespace tessera;
namespace fs = std::filesystem;

namespace {

/// Builds `text` as scene file DIR/t.pbrt and returns the warnings it printed.
std::vector<std::string> build_warnings(const fs::path& dir, const std::string& text) {
    std::vector<std::string> warnings;
    auto sink = [&](const std::string& w) { warnings.push_back(w); };
    SceneDesc d = parse_scene_string(text, (dir / "t.pbrt").string(), {sink});
    BuildOptions o;
    o.warnings = sink;
    build_scene(d, o);
    return warnings;
}

/// A 2x2 grey PFM (little-endian), written by hand so that the test needs no image library.
void write_grey_pfm(const fs::path& p) {
    FILE* f = std::fopen(p.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("PF\n2 2\n-1.0\n", f);
    const float v[12] = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f};
    std::fwrite(v, sizeof v, 1, f);
    std::fclose(f);
}

}  // namespace

TEST(SceneBuilder, FilteringTexturesTurnOnFootprintsSilently) {
    // pbrt-v4 filters image textures and checkerboards over the ray footprint, and steps bump
    // maps by it; Tessera does too (integrators/footprint.h), so such scenes ask the camera for
    // ray differentials and print no warning about texture filtering. Other scenes do not.
    const fs::path dir = fs::temp_directory_path() / ("tessera_builder_" + std::to_string(getpid()));
    fs::create_directories(dir);
    write_grey_pfm(dir / "grey.pfm");
    const auto footprints = [&](const std::string& world, std::vector<std::string>* warnings) {
        auto sink = [&](const std::string& w) { warnings->push_back(w); };
        SceneDesc d = parse_scene_string("WorldBegin\n" + world, (dir / "t.pbrt").string(), {sink});
        BuildOptions o;
        o.warnings = sink;
        return build_scene(d, o).settings.camera.texture_footprints;
    };
    std::vector<std::string> w;
    EXPECT_TRUE(footprints(
        "Texture \"a\" \"spectrum\" \"imagemap\" \"string filename\" \"grey.pfm\"\n"
        "Texture \"b\" \"float\" \"imagemap\" \"string filename\" \"grey.pfm\" \"string filter\" \"ewa\"\n"
        "Material \"diffuse\" \"texture reflectance\" \"a\"\nShape \"sphere\"\n"
        "Material \"conductor\" \"texture roughness\" \"b\"\nShape \"sphere\"\n", &w));
    for (const std::string& s : w) {
        EXPECT_EQ(s.find("MIP"), std::string::npos) << s;
        EXPECT_EQ(s.find("full resolution"), std::string::npos) << s;
    }
    EXPECT_TRUE(footprints("Texture \"c\" \"spectrum\" \"checkerboard\"\n"
                           "Material \"diffuse\" \"texture reflectance\" \"c\"\nShape \"sphere\"\n", &w));
    EXPECT_TRUE(footprints("Material \"diffuse\" \"float displacement\" 0.1\nShape \"sphere\"\n", &w));
    EXPECT_FALSE(footprints("Texture \"k\" \"spectrum\" \"constant\"\n"
                            "Material \"diffuse\" \"texture reflectance\" \"k\"\nShape \"sphere\"\n", &w));
    EXPECT_FALSE(footprints("Shape \"sphere\"\n", &w));
    fs::remove_all(dir);
}

TEST(SceneBuilder, ATextureNoMaterialUsesIsReportedOnceAsUnused) {
    // Bitterli's living-room declares an imagemap that nothing names; that is one warning naming
    // the texture, not a "parameter ... is not used" line per parameter.
    const fs::path dir = fs::temp_directory_path() / ("tessera_builder_u" + std::to_string(getpid()));
    fs::create_directories(dir);
    write_grey_pfm(dir / "grey.pfm");
    const std::vector<std::string> w = build_warnings(
        dir,
        "WorldBegin\n"
        "Texture \"leaf\" \"float\" \"imagemap\" \"string filename\" \"grey.pfm\" \"string filter\" \"trilinear\"\n"
        "Shape \"sphere\"\n");
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("t.pbrt:2:"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("Texture \"leaf\" is declared but never used"), std::string::npos) << w[0];
    fs::remove_all(dir);
}
