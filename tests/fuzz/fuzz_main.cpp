// libFuzzer entry point of one harness (TESSERA_FUZZ_HARNESS names its function); built once
// per harness as fuzz_<name> in TESSERA_FUZZ builds.
#include "fuzz_harnesses.h"

#ifdef TESSERA_FUZZ_OIIO
#include <OpenImageIO/imageio.h>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // One thread: OpenImageIO's pool would otherwise outlive each input (and each report).
    OIIO::attribute("threads", 1);
    // Warm-up: an unreadable file makes OpenImageIO try every format plugin once (DICOM loads a
    // dictionary for about a second), so that one-off cost is not charged to the first input
    // that fails to decode.
    const std::string junk = tessera::fuzz::write_temp_file("warmup.img", "junk", 4);
    OIIO::ImageInput::open(junk);
    OIIO::geterror();
    return 0;
}
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    return tessera::fuzz::TESSERA_FUZZ_HARNESS(data, size);
}
