// PLY reader speed: load_ply (one read of the file + parse) and parse_ply (parse only) of a
// binary PLY, by default a generated 708² grid (999,698 triangles, the scripts/bench mesh).
// Usage: tessera_geometry_ply_bench [Google Benchmark flags] [FILE.ply]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "geometry/ply_mesh.h"

namespace {

std::string g_path;

/// The grid of scripts/bench: n² vertices in the y = 0 plane, two triangles per cell.
void write_grid(const std::string& path, int n) {
    std::ofstream f(path, std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex " << n * n
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
      << 2 * (n - 1) * (n - 1) << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const float v[3] = {float(i) / float(n - 1) - 0.5f, 0, float(j) / float(n - 1) - 0.5f};
            f.write(reinterpret_cast<const char*>(v), sizeof v);
        }
    for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            const int a = j * n + i;
            const int t[2][3] = {{a, a + 1, a + n + 1}, {a, a + n + 1, a + n}};
            for (const auto& tri : t) {
                f.put(3);
                f.write(reinterpret_cast<const char*>(tri), sizeof tri);
            }
        }
}

void BM_LoadPly(benchmark::State& state) {
    size_t tris = 0;
    for (auto _ : state) {
        const tessera::MeshData m = tessera::load_ply(g_path);
        tris = m.indices.size() / 3 + m.quads.size() / 4;
        benchmark::DoNotOptimize(m.p.data());
    }
    state.counters["faces"] = double(tris);
    state.counters["faces_per_s"] =
        benchmark::Counter(double(tris), benchmark::Counter::kIsIterationInvariantRate);
    state.SetBytesProcessed(int64_t(state.iterations()) *
                            int64_t(std::filesystem::file_size(g_path)));
}

void BM_ParsePly(benchmark::State& state) {
    std::ifstream f(g_path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string bytes = ss.str();
    size_t tris = 0;
    for (auto _ : state) {
        const tessera::MeshData m = tessera::parse_ply(bytes, g_path);
        tris = m.indices.size() / 3 + m.quads.size() / 4;
        benchmark::DoNotOptimize(m.p.data());
    }
    state.counters["faces_per_s"] =
        benchmark::Counter(double(tris), benchmark::Counter::kIsIterationInvariantRate);
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bytes.size()));
}

BENCHMARK(BM_LoadPly)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ParsePly)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    bool generated = false;
    if (argc > 1) {
        g_path = argv[1];
    } else {
        g_path = (std::filesystem::temp_directory_path() / "tessera_ply_bench_grid.ply").string();
        write_grid(g_path, 708);
        generated = true;
    }
    try {
        tessera::load_ply(g_path);
    } catch (const std::exception& e) {
        std::cerr << e.what() << "\n";
        return 2;
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    if (generated) std::filesystem::remove(g_path);
    return 0;
}
