// Fuzz harness: scene text through the tokenizer, parser, scene builder and finish_scene, with
// the input split into several files ("#file NAME" lines) so Include and file parameters
// resolve inside the harness's temporary directory. TESSERA_FUZZ_VERBOSE=1 prints each refusal.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string_view>
#include <typeinfo>
#include <vector>

#include "fuzz_harnesses.h"
#include "fuzz_util.h"
#include "scene/parser.h"
#include "scene/scene_builder.h"

namespace tessera::fuzz {

namespace {

bool valid_name(std::string_view n) {
    if (n.empty() || n.size() > 40 || n[0] == '.') return false;
    return std::all_of(n.begin(), n.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
               c == '.' || c == '_' || c == '-';
    });
}

}  // namespace

int fuzz_scene(const uint8_t* data, size_t size) {
    const std::filesystem::path dir = temp_dir() / "scene";
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    std::filesystem::create_directories(dir, ec);
    if (ec) fail("cannot create " + dir.string());

    // Split at "#file NAME" lines (a pbrt comment, so a plain scene is one file).
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    std::string name = "main.pbrt";
    size_t start = 0, pos = 0;
    auto flush = [&](size_t end) {
        if (valid_name(name))
            write_temp_file("scene/" + name, text.data() + start, end - start);
    };
    while (pos <= text.size()) {
        const size_t eol = std::min(text.find('\n', pos), text.size());
        const std::string_view line = text.substr(pos, eol - pos);
        if (line.substr(0, 6) == "#file ") {
            flush(pos);
            name = std::string(line.substr(6));
            start = std::min(eol + 1, text.size());
        }
        pos = eol + 1;
    }
    flush(text.size());
    if (!std::filesystem::exists(dir / "main.pbrt")) return 0;

    try {
        const auto quiet = [](const std::string&) {};
        SceneDesc desc = parse_scene_file((dir / "main.pbrt").string(), {quiet});
        BuildOptions opt;
        opt.warnings = quiet;
        opt.lenient = size % 2 == 1;
        BuiltScene built = build_scene(desc, opt);
        finish_scene(built, 8, 8);
    } catch (const SceneError& e) {
        // the documented refusal: a located error
        if (std::getenv("TESSERA_FUZZ_VERBOSE")) std::fprintf(stderr, "refused: %s\n", e.what());
    } catch (const std::exception& e) {
        fail(std::string("scene: unlocated ") + typeid(e).name() + ": " + e.what());
    }
    return 0;
}

}  // namespace tessera::fuzz
