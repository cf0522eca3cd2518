// Fuzz harness: image-texture bytes (written to a file whose extension the first byte picks)
// through read_rgb_image, then an ImageSpectrumTexture of the result, evaluated at a few uv.
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "fuzz_harnesses.h"
#include "fuzz_util.h"
#include "materials/textures.h"
#include "spectral/sampled.h"

namespace tessera::fuzz {

int fuzz_image(const uint8_t* data, size_t size) {
    if (size < 2) return 0;
    static const char* const kExt[] = {"png", "exr", "pfm", "hdr", "tga", "ppm", "bmp", "jpg"};
    const char* ext = kExt[data[0] % 8];
    const char* const kEnc[] = {"sRGB", "linear", "gamma 2.2"};
    const auto enc = ColorEncoding::parse(kEnc[(data[0] >> 3) % 3]);
    const std::string path =
        write_temp_file(std::string("image.") + ext, data + 1, size - 1);
    try {
        const RgbImage img = read_rgb_image(path, *enc);
        if (img.width <= 0 || img.height <= 0 ||
            img.rgb.size() != size_t(img.width) * size_t(img.height) * 3)
            fail("image: read an image whose texels do not match its size");
        ImageTextureOptions opt;
        opt.wrap = WrapMode((data[0] >> 5) % 3);
        opt.bilinear = (data[0] >> 7) != 0;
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
