// Fuzz harness: partial-file bytes through read_partial (and a one-part merge); an odd first
// byte appends the right FNV-1a checksum so mutations reach the fields behind the checksum.
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "film/partial_file.h"
#include "fuzz_harnesses.h"
#include "fuzz_util.h"

namespace tessera::fuzz {

int fuzz_partial(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
    if (data[0] & 1) {
        uint64_t h = 14695981039346656037ull;  // FNV-1a, as the writer's checksum
        for (unsigned char c : bytes) {
            h ^= c;
            h *= 1099511628211ull;
        }
        for (int i = 0; i < 8; ++i) bytes.push_back(char(uint8_t(h >> (8 * i))));
    }
    const std::string path = write_temp_file("partial.tsp", bytes.data(), bytes.size());
    try {
        PartialFile pf = read_partial(path);
        if (pf.film.accum().data().empty()) fail("partial: read a film without sums");
        merge_partial_files({pf});
    } catch (const std::runtime_error&) {
        // the documented refusal
    } catch (const std::exception& e) {
        fail(std::string("partial: ") + typeid(e).name() + ": " + e.what());
    }
    return 0;
}

}  // namespace tessera::fuzz
