// Scene-level helper the unit tests share: build a scene fragment and report its error.
#pragma once

#include <string>

#include "scene/parser.h"
#include "scene/scene_builder.h"

namespace tessera {

/// Parses and builds "WorldBegin\n" + world + "\n" as file t.pbrt (so `world` starts on line
/// 2); returns the SceneError message, or "" when the scene builds. Warnings are discarded.
inline std::string scene_build_error(const std::string& world) {
    try {
        SceneDesc d = parse_scene_string("WorldBegin\n" + world + "\n", "t.pbrt",
                                         {[](const std::string&) {}});
        BuildOptions o;
        o.warnings = [](const std::string&) {};
        build_scene(d, o);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

}  // namespace tessera
