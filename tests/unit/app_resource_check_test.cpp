// Pre-render checks: the /proc and cgroup parsers, the render memory arithmetic (exact and
// saturating), output-path problems, and make_render_job refusing out-of-domain scene parameters
// and flags with located errors before anything scales with the image.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/render_job.h"
#include "app/resource_check.h"
#include "scene/params.h"
#include "scene_test_util.h"

namespace tessera {
namespace {

namespace fs = std::filesystem;

TEST(ResourceCheck, ParsesMemAvailableInBytes) {
    const std::string meminfo =
        "MemTotal:       32780468 kB\nMemFree:         1000000 kB\nMemAvailable:   "
        "23401100 kB\nBuffers:          1024 kB\n";
    ASSERT_TRUE(parse_meminfo_available(meminfo));
    EXPECT_EQ(*parse_meminfo_available(meminfo), 23401100ull * 1024);
    EXPECT_FALSE(parse_meminfo_available("MemTotal: 5 kB\n"));
    EXPECT_FALSE(parse_meminfo_available("MemAvailable: lots\n"));
}

TEST(ResourceCheck, FindsCgroupPaths) {
    EXPECT_EQ(parse_cgroup_v2_path("0::/user.slice/job-7\n").value_or("?"), "/user.slice/job-7");
    EXPECT_FALSE(parse_cgroup_v2_path("4:memory:/a\n"));
    const std::string v1 = "5:cpu,cpuacct:/x\n4:memory:/slurm/uid_0/job_12\n";
    EXPECT_EQ(parse_cgroup_v1_memory_path(v1).value_or("?"), "/slurm/uid_0/job_12");
    EXPECT_EQ(parse_cgroup_v1_memory_path("3:blkio,memory:/b\n").value_or("?"), "/b");
    EXPECT_FALSE(parse_cgroup_v1_memory_path("0::/only-v2\n"));
}

TEST(ResourceCheck, AvailableMemoryNamesItsSource) {
    const MemoryLimit m = available_memory();
    // This machine has a /proc/meminfo, so at least MemAvailable bounds it.
    EXPECT_LT(m.bytes, UINT64_MAX);
    EXPECT_FALSE(m.source.empty());
}

TEST(ResourceCheck, RenderMemoryCountsFilmTilesAndWindows) {
    RenderShape s;
    s.region_width = 100;
    s.region_height = 50;
    s.channels = 22;
    s.value_channels = 19;
    s.border = 1;
    s.threads = 2;
    s.tile_size = 32;
    s.tile_multiplier = 1.5;
    const RenderMemory m = render_memory(s);
    EXPECT_EQ(m.master, 100ull * 50 * 22 * 8);
    // ceil(2 × 1.5) = 3 tiles of (32 + 2)² pixels.
    EXPECT_EQ(m.tiles, 3ull * 34 * 34 * 22 * 8);
    // Sample area 102 × 52: 4 × 2 windows of 32 B.
    EXPECT_EQ(m.windows, 4ull * 2 * 32);
    EXPECT_EQ(m.total(), m.master + m.tiles + m.windows + m.write);
    s.stochastic = true;
    const RenderMemory st = render_memory(s);
    // One image of the sample area plus its border per thread.
    EXPECT_EQ(st.tiles, 2ull * 104 * 54 * 22 * 8);
    EXPECT_EQ(st.windows, 0u);
}

TEST(ResourceCheck, RenderMemorySaturatesInsteadOfWrapping) {
    RenderShape s;
    s.region_width = 2000000000;
    s.region_height = 2000000000;
    s.channels = 22;
    const RenderMemory m = render_memory(s);
    EXPECT_EQ(m.master, UINT64_MAX);  // 7e20 B does not fit 64 bits
    EXPECT_EQ(m.total(), UINT64_MAX);
    EXPECT_EQ(format_bytes(m.total()), "more than 16 EiB");
}

TEST(ResourceCheck, FormatsBytes) {
    EXPECT_EQ(format_bytes(512), "512 B");
    EXPECT_EQ(format_bytes(1536), "1.5 KiB");
    EXPECT_EQ(format_bytes(3ull << 30), "3 GiB");
}

TEST(ResourceCheck, TileCountMatchesTheSamplerAndCapsIt) {
    EXPECT_EQ(tile_count_checked(10, 1.1), 11);
    EXPECT_EQ(tile_count_checked(2, 1.5), 3);
    EXPECT_EQ(tile_count_checked(1, 0.01), 1);
    EXPECT_EQ(tile_count_checked(2, 1e12), -1);
}

TEST(ResourceCheck, OutputPathProblems) {
    const fs::path dir = fs::temp_directory_path() / ("tessera_rc_" + std::to_string(getpid()));
    fs::create_directories(dir);
    EXPECT_EQ(output_path_problem((dir / "x.exr").string()), "");
    EXPECT_NE(output_path_problem("/nonexistent-tessera/dir/x.exr").find("does not exist"),
              std::string::npos);
    std::ofstream((dir / "file").string()) << "x";
    EXPECT_NE(output_path_problem((dir / "file" / "x.exr").string()).find("not a directory"),
              std::string::npos);
    EXPECT_NE(output_path_problem(dir.string()).find("is a directory"), std::string::npos);
    if (geteuid() != 0) {  // root writes anywhere
        fs::create_directories(dir / "ro");
        fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
        EXPECT_NE(output_path_problem((dir / "ro" / "x.exr").string()).find("not writable"),
                  std::string::npos);
        fs::permissions(dir / "ro", fs::perms::owner_all);
    }
    fs::remove_all(dir);
}

/// make_render_job on a scene text written to a temp file; the error text ("" when it builds).
struct JobResult {
    std::string scene_error, flag_error, path;
};
JobResult job_error(const std::string& text, RenderCommandOptions o = {}) {
    JobResult r;
    r.path = (fs::temp_directory_path() / ("tessera_rc_" + std::to_string(getpid()) + ".pbrt"))
                 .string();
    std::ofstream(r.path) << text;
    o.scene = r.path;
    o.quiet = true;
    try {
        make_render_job(o);
    } catch (const SceneError& e) {
        r.scene_error = e.what();
    } catch (const FlagError& e) {
        r.flag_error = e.what();
    }
    std::remove(r.path.c_str());
    return r;
}

const std::string kWorld = "Camera \"perspective\"\nWorldBegin\nShape \"sphere\"\n";

TEST(ResourceCheck, HugeFilmIsALocatedErrorNamingTheSize) {
    const JobResult r = job_error(
        "Film \"rgb\" \"integer xresolution\" [2000000000] \"integer yresolution\" [2000000000]\n" +
        kWorld);
    EXPECT_EQ(r.scene_error.rfind(r.path + ":1:12: error: Film \"rgb\": parameter \"integer "
                                  "xresolution\": the 2000000000x2000000000 image",
                                  0),
              0u)
        << r.scene_error;
    EXPECT_NE(r.scene_error.find("needs more than 16 EiB"), std::string::npos) << r.scene_error;
    EXPECT_NE(r.scene_error.find("available"), std::string::npos) << r.scene_error;
}

TEST(ResourceCheck, FilmLargerThanMemoryNamesTheFigureAndTheLimit) {
    // 300000 × 300000 × ≥ 4 channels × 8 B = 2.9 TB: more than any test machine has.
    const JobResult r = job_error(
        "Film \"rgb\" \"integer yresolution\" [300001] \"integer xresolution\" [300000]\n" + kWorld);
    EXPECT_NE(r.scene_error.find(":1:12: error: Film \"rgb\": parameter \"integer yresolution\""),
              std::string::npos)
        << r.scene_error;
    EXPECT_NE(r.scene_error.find("TiB (master image"), std::string::npos) << r.scene_error;
    RenderCommandOptions o;
    o.resolution = "60000x60000";  // 60000² × 22 × 8 B = 590 GiB
    const JobResult f = job_error(kWorld, o);
    EXPECT_EQ(f.flag_error.rfind("--resolution: the 60000x60000 image", 0), 0u) << f.flag_error;
}

TEST(ResourceCheck, AbsurdCountsAreFlagErrors) {
    RenderCommandOptions o;
    o.threads = 100000;
    EXPECT_EQ(job_error(kWorld, o).flag_error.rfind("--threads: 100000 is more than", 0), 0u);
    o = {};
    o.tile_size = 2000000000;
    EXPECT_EQ(job_error(kWorld, o).flag_error.rfind("--tile-size: 2000000000", 0), 0u);
    o = {};
    o.spp = UINT64_MAX;
    EXPECT_EQ(job_error(kWorld, o).flag_error.rfind("--spp: 18446744073709551615 samples", 0),
              0u);
    o = {};
    o.sample_range = "0:4294967296";
    EXPECT_EQ(job_error(kWorld, o).flag_error.rfind("--sample-range: 0:4294967296", 0), 0u);
    o = {};
    o.tile_multiplier = 1e12;
    EXPECT_EQ(job_error(kWorld, o).flag_error.rfind("--tile-multiplier:", 0), 0u);
    o = {};
    o.sampler = "stochastic";
    o.threads = 4000;
    o.resolution = "8000x8000";  // 4000 full images of 11 GB
    EXPECT_EQ(job_error(kWorld, o).flag_error.rfind("--threads/--sampler stochastic", 0), 0u);
    o = {};
    o.filter_radius = 100;
    EXPECT_EQ(job_error(kWorld, o).flag_error.rfind("--filter-radius: ", 0), 0u);
    // A sane job builds.
    o = {};
    o.resolution = "8x8";
    const JobResult ok = job_error(kWorld, o);
    EXPECT_EQ(ok.flag_error + ok.scene_error, "");
}

TEST(ResourceCheck, NegativePixelsamplesIsLocated) {
    // pbrt-v4 would render this; Tessera used to clamp it to 1 silently.
    const JobResult r = job_error("Sampler \"halton\" \"integer pixelsamples\" [-3]\n" + kWorld);
    EXPECT_NE(r.scene_error.find(":1:18: error: Sampler \"halton\": parameter \"integer "
                                 "pixelsamples\": must be >= 1"),
              std::string::npos)
        << r.scene_error;
}

// Out-of-domain parameters of the scene builder: each a located error at its parameter.
TEST(ResourceCheck, OutOfDomainSceneParametersAreLocated) {
    auto err = [](const std::string& head, const std::string& world = "Shape \"sphere\"") {
        const JobResult r = job_error(head + "\nCamera \"perspective\"\nWorldBegin\n" + world + "\n");
        return r.scene_error;
    };
    auto has = [](const std::string& text, const std::string& part) {
        return text.find(part) != std::string::npos;
    };
    EXPECT_TRUE(has(err("Sampler \"independent\" \"integer pixelsamples\" [0]"),
                    ":1:23: error: Sampler \"independent\": parameter \"integer pixelsamples\": "
                    "must be >= 1"));
    EXPECT_TRUE(has(err("Film \"rgb\" \"integer xresolution\" [-5]"),
                    ":1:12: error: Film \"rgb\": parameter \"integer xresolution\": must be "
                    "positive"));
    EXPECT_TRUE(has(err("Film \"rgb\" \"float cropwindow\" [0.5 0.2 0 1]"),
                    "parameter \"float cropwindow\": needs x0 < x1"));
    EXPECT_TRUE(has(err("Film \"rgb\" \"float cropwindow\" [0 1 0 2]"),
                    "parameter \"float cropwindow\": values must lie in [0, 1]"));
    EXPECT_TRUE(has(err("Film \"rgb\" \"float iso\" [-100]"), "parameter \"float iso\": must be > 0"));
    EXPECT_TRUE(has(err("Film \"spectral\" \"integer nbuckets\" [0]"),
                    ":1:17: error: Film \"spectral\": parameter \"integer nbuckets\": spectral "
                    "film: bands must be in 1..4096"));
    EXPECT_TRUE(has(err("PixelFilter \"gaussian\" \"float sigma\" [-1]"),
                    "parameter \"float sigma\": must be > 0"));
    EXPECT_TRUE(has(err("PixelFilter \"box\" \"float xradius\" [-1] \"float yradius\" [-1]"),
                    "parameter \"float xradius\": must lie in (0, 30] pixels"));
    EXPECT_TRUE(has(err("PixelFilter \"box\" \"float xradius\" [100] \"float yradius\" [100]"),
                    "parameter \"float xradius\": must lie in (0, 30] pixels"));
    EXPECT_TRUE(has(err("Integrator \"path\" \"integer maxdepth\" [-2]"),
                    "parameter \"integer maxdepth\": must be >= 0"));
    // Camera parameters: the Camera directive sits on line 1 here.
    const std::string cam_fov =
        job_error("Camera \"perspective\" \"float fov\" [-5]\nWorldBegin\nShape \"sphere\"\n")
            .scene_error;
    EXPECT_TRUE(has(cam_fov, ":1:22: error: Camera \"perspective\": parameter \"float fov\": must "
                             "lie in (0, 180) degrees"))
        << cam_fov;
    EXPECT_TRUE(has(job_error("Camera \"perspective\" \"float lensradius\" [-1]\nWorldBegin\n")
                        .scene_error,
                    "parameter \"float lensradius\": must be >= 0"));
    EXPECT_TRUE(has(job_error("Camera \"perspective\" \"float shutteropen\" [1] \"float "
                              "shutterclose\" [0]\nWorldBegin\n")
                        .scene_error,
                    "parameter \"float shutterclose\": must not be less than shutteropen"));
    EXPECT_TRUE(has(job_error("Camera \"orthographic\" \"float screenwindow\" [1 -1 -1 1]\n"
                              "WorldBegin\n")
                        .scene_error,
                    "parameter \"float screenwindow\": needs x0 < x1"));
    // Lights (world block, line 2 of scene_build_error's text).
    EXPECT_TRUE(has(scene_build_error("LightSource \"spot\" \"float coneangle\" [-30]"),
                    "t.pbrt:2:20: error: LightSource \"spot\": parameter \"float coneangle\": "
                    "must lie in (0, 180] degrees"));
    EXPECT_TRUE(has(scene_build_error("LightSource \"point\" \"float power\" [-1]"),
                    "parameter \"float power\": must be >= 0"));
    EXPECT_TRUE(has(scene_build_error("LightSource \"distant\" \"float illuminance\" [-1]"),
                    "parameter \"float illuminance\": must be >= 0"));
    EXPECT_TRUE(has(scene_build_error("AttributeBegin\nAreaLightSource \"diffuse\" \"float power\" "
                                      "[-5]\nShape \"sphere\"\nAttributeEnd"),
                    "t.pbrt:3:27: error: AreaLightSource \"diffuse\": parameter \"float power\": "
                    "must be >= 0"));
    // The defaults and valid values still build.
    EXPECT_EQ(err("Sampler \"independent\" \"integer pixelsamples\" [1]"), "");
}

}  // namespace
}  // namespace tessera
