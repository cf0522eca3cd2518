// Shared pieces of the fuzz harnesses: the failure report and a private temporary directory
// (one per process, removed at exit) for readers that take a path.
#include "fuzz_util.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "fuzz_harnesses.h"

namespace tessera::fuzz {

std::string& current_input() {
    static std::string name;
    return name;
}

void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz harness failure: %s\n", what.c_str());
    if (!current_input().empty()) std::fprintf(stderr, "  input: %s\n", current_input().c_str());
    std::fflush(stderr);
    std::abort();
}

namespace {

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        const char* t = std::getenv("TMPDIR");
        std::string tmpl = std::string(t && *t ? t : "/tmp") + "/tessera-fuzz-XXXXXX";
        if (!mkdtemp(tmpl.data())) fail("cannot create a temporary directory " + tmpl);
        path = tmpl;
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

}  // namespace

const std::filesystem::path& temp_dir() {
    static TempDir dir;
    return dir.path;
}

std::string write_temp_file(const std::string& name, const void* data, size_t size) {
    const std::filesystem::path p = temp_dir() / name;
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), std::streamsize(size));
    out.close();
    if (!out) fail("cannot write " + p.string());
    return p.string();
}

}  // namespace tessera::fuzz
