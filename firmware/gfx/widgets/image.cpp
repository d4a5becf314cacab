#include "widgets/image.h"

#include <png.h>

#include <string>

#include "marq/base/error.h"
#include "paint/pixel_math.h"

namespace marq::gfx::ui {
namespace {

// A UI picture larger than this is a mistake (and would be a huge buffer).
constexpr png_uint_32 kMaxSide = 8192;

}  // namespace

Image loadPng(const std::filesystem::path& file) {
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    if (png_image_begin_read_from_file(&png, file.c_str()) == 0) {
        const std::string why = png.message;
        png_image_free(&png);
        throw Error::inFile(file, "cannot read the PNG image: " + why);
    }
    if (png.width == 0 || png.height == 0 || png.width > kMaxSide || png.height > kMaxSide) {
        png_image_free(&png);
        throw Error::inFile(file, "the image is " + std::to_string(png.width) + "x" +
                                      std::to_string(png.height) + "; images may be 1.." +
                                      std::to_string(kMaxSide) + " pixels a side");
    }
    // BGRA bytes in memory are 0xAARRGGBB words on a little-endian CPU;
    // the words are assembled explicitly below so big-endian works as well.
    png.format = PNG_FORMAT_BGRA;
    std::vector<std::uint8_t> bytes(PNG_IMAGE_SIZE(png));
    if (png_image_finish_read(&png, nullptr, bytes.data(), 0, nullptr) == 0) {
        const std::string why = png.message;
        png_image_free(&png);
        throw Error::inFile(file, "cannot decode the PNG image: " + why);
    }
    Image image;
    image.width = static_cast<int>(png.width);
    image.height = static_cast<int>(png.height);
    image.pixels.resize(static_cast<std::size_t>(image.width) *
                        static_cast<std::size_t>(image.height));
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        const std::uint8_t* p = &bytes[i * 4];
        image.pixels[i] =
            pixel::premultiply((std::uint32_t{p[3]} << 24) | (std::uint32_t{p[2]} << 16) |
                               (std::uint32_t{p[1]} << 8) | std::uint32_t{p[0]});
    }
    return image;
}

}  // namespace marq::gfx::ui
