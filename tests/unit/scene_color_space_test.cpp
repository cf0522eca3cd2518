// Scene-level ColorSpace semantics (pbrt-v4): the film's output colour space is the one in effect
// at the Film directive, which Tessera supports for sRGB only; rgb values follow the directive.
#include <gtest/gtest.h>

#include <string>

#include "scene/parser.h"
#include "scene/scene_builder.h"

namespace tessera {
namespace {

std::string build_error(const std::string& text) {
    try {
        SceneDesc d = parse_scene_string(text, "t.pbrt", {[](const std::string&) {}});
        BuildOptions o;
        o.warnings = [](const std::string&) {};
        build_scene(d, o);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

const char* kWorld =
    "WorldBegin\n"
    "LightSource \"distant\" \"rgb L\" [0.9 0.5 0.2]\n"
    "Material \"diffuse\" \"rgb reflectance\" [0.2 0.6 0.1]\n"
    "Shape \"sphere\"\n";

TEST(SceneColorSpace, FilmInANonSrgbSpaceIsRefusedAtTheFilm) {
    EXPECT_EQ(build_error("ColorSpace \"aces2065-1\"\nFilm \"rgb\"\n" + std::string(kWorld)),
              "t.pbrt:2:1: error: Film \"rgb\": output colour space \"aces2065-1\" (the "
              "ColorSpace in effect at Film) is not supported: Tessera writes linear sRGB; give "
              "ColorSpace after Film to use it for rgb values only");
}

TEST(SceneColorSpace, RgbValuesInEverySpaceBuild) {
    for (const char* cs : {"srgb", "dci-p3", "rec2020", "aces2065-1"})
        EXPECT_EQ(build_error("Film \"rgb\"\nColorSpace \"" + std::string(cs) + "\"\n" + kWorld),
                  "")
            << cs;
    // without a Film directive the film is sRGB whatever ColorSpace says (pbrt-v4's default)
    EXPECT_EQ(build_error("ColorSpace \"rec2020\"\n" + std::string(kWorld)), "");
}

}  // namespace
}  // namespace tessera
