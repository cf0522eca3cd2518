// Helpers the image-reading unit tests share: a per-process scratch directory and writing test
// images with OpenImageIO (the tests link it; the renderer only loads it as a module).
#pragma once

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace tessera::testing {

/// A scratch directory unique to this process and `tag`, removed at exit.
inline std::filesystem::path image_scratch_dir(const std::string& tag) {
    namespace fs = std::filesystem;
    fs::path d = fs::temp_directory_path() / ("tessera_" + tag + "_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
}

/// Writes w×h×nc values of `type` to path with OpenImageIO (format from the extension).
inline void write_image_with_oiio(const std::filesystem::path& path, int w, int h, int nc,
                                  OIIO::TypeDesc type, const void* data) {
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out) << OIIO::geterror();
    OIIO::ImageSpec spec(w, h, nc, type);
    ASSERT_TRUE(out->open(path.string(), spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(type, data)) << out->geterror();
    out->close();
}

}  // namespace tessera::testing
