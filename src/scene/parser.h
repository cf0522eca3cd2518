// pbrt-v4 scene-file front end: tokens → one handler per directive → SceneDesc entities.
// Accepts any type string for shapes/materials/lights (the builder checks support) but rejects
// malformed input with a SceneError at file:line:col.
#pragma once

#include <string>

#include "scene/params.h"
#include "scene/scene_desc.h"

namespace tessera {

struct ParseOptions {
    /// Receives "file:line:col: warning: ..." lines (ignored directives, deprecated syntax).
    /// Empty: warnings go to std::cerr.
    WarningSink warnings;
};

/// Parses the scene file at `path` (Include/Import paths are relative to the including file's
/// directory). Throws SceneError: a missing top-level file names the path; a missing included
/// file is reported at the Include directive's file name argument.
/// Not thread-safe with respect to `options.warnings`; otherwise reentrant.
SceneDesc parse_scene_file(const std::string& path, const ParseOptions& options = {});

/// Parses `text` as if it were the file `pseudo_filename` (used for locations and to resolve
/// relative Include/spectrum paths).
SceneDesc parse_scene_string(const std::string& text, const std::string& pseudo_filename,
                             const ParseOptions& options = {});

}  // namespace tessera
