// Fuzz harness: image-texture bytes (written to a file whose extension the first byte picks)
// through read_rgb_image, then an ImageSpectrumTexture of the result, evaluated at a few uv.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>

#include "fuzz_harnesses.h"
#include "fuzz_util.h"
#include "film/image_file.h"
#include "materials/textures.h"
#include "spectral/sampled.h"

namespace tessera::fuzz {

int fuzz_image(const uint8_t* data, size_t size) {
    if (size < 2) return 0;
    static const char* const kExt[] = {"png", "exr", "pfm", "hdr", "tga", "ppm", "bmp", "jpg"};
    const char* ext = kExt[data[0] % 8];
    const char* const kEnc[] = {"sRGB", "linear", "gamma 2.2"};
    const auto enc = ColorEncoding::parse(kEnc[(data[0] >> 3) % 3]);
    // OpenEXR files are skipped: OpenEXR 3.1's header reader allocates and zeroes whatever size
    // an attribute declares (tests/fuzz/third-party/image/: 150 bytes, 2.5 s under ASan), a
    // slow path in the library that no check of ours can avoid and that would end every run.
    if (size >= 5 && data[1] == 0x76 && data[2] == 0x2f && data[3] == 0x31 && data[4] == 0x01)
        return 0;
    const std::string path =
        write_temp_file(std::string("image.") + ext, data + 1, size - 1);
    // Images declaring more than 2^22 values are refused from their header (set_image_value_cap):
    // a few bytes can declare any size (a 91-byte BMP says 1048580 x 3, 37 MB and ~2 s under ASan
    // before OpenImageIO finds the end of the file), and refusing sizes against the memory
    // available is the resource checks' job; this harness fuzzes the decoding of what fits.
    // (Reset on return: the unit tests replay this harness in the process of every other test.)
    struct Cap {
        Cap() { set_image_value_cap(uint64_t(1) << 22); }
        ~Cap() { set_image_value_cap(0); }
    } cap;
    try {
        const RgbImage img = read_rgb_image(path, *enc);
        if (img.width <= 0 || img.height <= 0 ||
            img.rgb.size() != size_t(img.width) * size_t(img.height) * 3)
            fail("image: read an image whose texels do not match its size");
        ImageTextureOptions opt;
        opt.wrap = WrapMode((data[0] >> 5) % 3);
        opt.filter = (data[0] >> 7) != 0 ? MipFilter::kBilinear : MipFilter::kPoint;
        const ImageSpectrumTexture tex(img, opt);
        const SampledWavelengths wl = SampledWavelengths::sample_visible(0.5f);
        for (float u : {-1.5f, 0.0f, 0.3f, 1.0f, 7.25f}) {
            SurfacePoint sp;
            sp.uv = {u, 1 - u};
            (void)tex.eval(sp, wl);
        }
    } catch (const std::runtime_error&) {
        // the documented refusal
    } catch (const std::exception& e) {
        fail(std::string("image: ") + typeid(e).name() + ": " + e.what());
    }
    return 0;
}

}  // namespace tessera::fuzz
