// The lazily loaded OpenImageIO module: --version and a Cornell-box render (EXR and PNG) never
// map libOpenImageIO, reading an EXR back does, and a missing module is a clear error.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "oiio/oiio_module.h"

namespace tessera {
namespace {

const std::string kTessera = std::string(TESSERA_BINARY_DIR) + "/tessera";
const std::string kCornell =
    std::string(TESSERA_SOURCE_DIR) + "/references/scenes/cornell-box/cornell-box.pbrt";

struct CommandResult {
    int status;
    std::string output;
};

/// Runs a shell command, stdout and stderr together.
CommandResult run(const std::string& cmd) {
    CommandResult r{-1, ""};
    std::FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf{};
    size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
    r.status = pclose(p);
    return r;
}

/// Shared objects the dynamic loader opened while running cmd (LD_DEBUG=files).
std::string loaded_files(const std::string& cmd) { return run("LD_DEBUG=files " + cmd).output; }

std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("tessera_oiio_" + name)).string();
}

TEST(OiioLoader, VersionDoesNotMapOpenImageIO) {
    ASSERT_TRUE(std::filesystem::exists(kTessera)) << kTessera;
    const std::string files = loaded_files(kTessera + " --version");
    EXPECT_NE(files.find("libembree"), std::string::npos) << "LD_DEBUG output not as expected";
    EXPECT_EQ(files.find("libOpenImageIO"), std::string::npos);
    EXPECT_EQ(files.find("libtessera_oiio"), std::string::npos);
}

TEST(OiioLoader, CornellRenderWithPngDoesNotMapOpenImageIOButReadingBackDoes) {
    const std::string exr = temp_path("cornell.exr"), png = temp_path("cornell.png");
    const std::string render = kTessera + " render " + kCornell +
                               " --resolution 16x16 --spp 1 --threads 1 -o " + exr + " --png " + png;
    const std::string files = loaded_files(render);
    ASSERT_TRUE(std::filesystem::exists(exr) && std::filesystem::exists(png)) << files;
    EXPECT_EQ(files.find("libOpenImageIO"), std::string::npos);
    // The positive control: hashing the EXR reads it through the module, which maps OIIO.
    const std::string hash = loaded_files(kTessera + " hash " + exr);
    EXPECT_NE(hash.find("libtessera_oiio"), std::string::npos);
    EXPECT_NE(hash.find("libOpenImageIO"), std::string::npos);
    std::filesystem::remove(exr);
    std::filesystem::remove(png);
}

TEST(OiioLoader, MissingModuleIsAClearError) {
    const std::string exr = temp_path("missing.exr");
    ASSERT_EQ(run(kTessera + " render " + kCornell + " --resolution 8x8 --spp 1 --threads 1 -o " +
                  exr).status,
              0);
    const CommandResult r = run("TESSERA_OIIO_MODULE=/nonexistent_tessera/libtessera_oiio.so " + kTessera +
                      " hash " + exr);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find("cannot read image '" + exr + "'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("OpenImageIO module"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("/nonexistent_tessera/libtessera_oiio.so"), std::string::npos)
        << r.output;
    std::filesystem::remove(exr);
}

TEST(OiioLoader, InProcessReadLoadsTheModuleOnce) {
    oiio::OiioImage im;
    std::string err;
    EXPECT_FALSE(oiio::read("/nonexistent_dir_tessera/x.exr", &im, &err));
    EXPECT_FALSE(err.empty());
    EXPECT_TRUE(oiio::loaded());  // the module loaded; the file was what failed
    EXPECT_EQ(oiio::api().abi_version, oiio::kAbiVersion);
}

}  // namespace
}  // namespace tessera
