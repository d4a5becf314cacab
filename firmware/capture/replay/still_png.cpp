// PNG stills through libpng's progressive-free row API, decoded straight to
// 8-bit luminance (the transforms of still_image.h).

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

#include "marq/base/error.h"
#include "marq/capture/still_image.h"
#include "replay/still_file.h"

namespace marq::capture {
namespace {

// BT.601 luma weights in libpng's fixed point (1/100000), the Y' a JPEG
// file stores, so that PNG and JPEG copies of a picture agree.
constexpr png_fixed_point kRedWeight = 29900;
constexpr png_fixed_point kGreenWeight = 58700;

// What libpng's callbacks see: the file's bytes and where reading got to
// (for messages), and the last error's text. Trivially destructible, as
// everything must be that a longjmp out of libpng crosses.
struct PngInput {
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
    std::size_t pos = 0;
    char message[256] = {};
};

[[noreturn]] void onPngError(png_structp png, png_const_charp message) {
    auto* input = static_cast<PngInput*>(png_get_error_ptr(png));
    std::snprintf(input->message, sizeof input->message, "%s", message);
    png_longjmp(png, 1);
}

// Warnings concern ancillary chunks (a bad iCCP profile, a CRC error in a
// text chunk) that libpng skips; the pixels are not affected.
void onPngWarning(png_structp, png_const_charp) {}

void readFromMemory(png_structp png, png_bytep out, png_size_t length) {
    auto* input = static_cast<PngInput*>(png_get_io_ptr(png));
    if (length > input->size - input->pos)
        png_error(png, "truncated: the file ends inside a chunk");
    std::memcpy(out, input->data + input->pos, length);
    input->pos += length;
}

/// libpng's reader and info, destroyed with the loader (also after an error).
class PngReader {
public:
    explicit PngReader(PngInput& input) {
        png_ = png_create_read_struct(PNG_LIBPNG_VER_STRING, &input, onPngError, onPngWarning);
        if (png_ == nullptr) throw Error("cannot create libpng reader");
        info_ = png_create_info_struct(png_);
        if (info_ == nullptr) {
            png_destroy_read_struct(&png_, nullptr, nullptr);
            throw Error("cannot create libpng info");
        }
        png_set_read_fn(png_, &input, readFromMemory);
    }
    ~PngReader() { png_destroy_read_struct(&png_, &info_, nullptr); }
    PngReader(const PngReader&) = delete;
    PngReader& operator=(const PngReader&) = delete;

    png_structp png() const { return png_; }
    png_infop info() const { return info_; }

private:
    png_structp png_ = nullptr;
    png_infop info_ = nullptr;
};

// libpng reports errors by longjmp to the setjmp of the function running,
// so the two steps below hold only trivially destructible state and return
// nullptr on success, libpng's message on failure.

// Reads the header and sets up the transforms to 8-bit grey; the passes
// (7 for Adam7, else 1) and the size go to the out-parameters.
const char* readHeader(const PngReader& reader, PngInput& input, int* width, int* height,
                       int* passes) {
    png_structp png = reader.png();
    png_infop info = reader.info();
    if (setjmp(png_jmpbuf(png))) return input.message;
    png_set_user_limits(png, detail::kMaxStillDimension, detail::kMaxStillDimension);
    png_read_info(png, info);
    const int colorType = png_get_color_type(png, info);
    const int bitDepth = png_get_bit_depth(png, info);
    if (colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (colorType == PNG_COLOR_TYPE_GRAY && bitDepth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (bitDepth == 16) png_set_scale_16(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if ((colorType & PNG_COLOR_MASK_ALPHA) || png_get_valid(png, info, PNG_INFO_tRNS)) {
        // Transparent parts become paper white, where a printed marker lies.
        png_color_16 white{};
        white.red = white.green = white.blue = white.gray = 255;
        png_set_background_fixed(png, &white, PNG_BACKGROUND_GAMMA_SCREEN, 0, PNG_FP_1);
    }
    if (colorType & PNG_COLOR_MASK_COLOR || colorType == PNG_COLOR_TYPE_PALETTE) {
        png_set_rgb_to_gray_fixed(png, PNG_ERROR_ACTION_NONE, kRedWeight, kGreenWeight);
    }
    *passes = png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_channels(png, info) != 1 || png_get_bit_depth(png, info) != 8) {
        std::snprintf(input.message, sizeof input.message,
                      "colour type %d at %d bits did not convert to 8-bit grey", colorType,
                      bitDepth);
        return input.message;
    }
    *width = static_cast<int>(png_get_image_width(png, info));
    *height = static_cast<int>(png_get_image_height(png, info));
    return nullptr;
}

// Decodes every pass into `pixels` (width x height) and reads to IEND.
const char* readRows(const PngReader& reader, PngInput& input, std::uint8_t* pixels, int width,
                     int height, int passes) {
    png_structp png = reader.png();
    if (setjmp(png_jmpbuf(png))) return input.message;
    for (int pass = 0; pass < passes; ++pass) {
        for (int y = 0; y < height; ++y) {
            png_read_row(png, pixels + static_cast<std::size_t>(y) * width, nullptr);
        }
    }
    png_read_end(png, nullptr);
    return nullptr;
}

}  // namespace

StillImage StillImage::loadPng(const std::filesystem::path& file) {
    const std::vector<std::uint8_t> bytes = detail::readWholeFile(file);
    constexpr std::size_t kSignatureSize = 8;
    if (bytes.size() < kSignatureSize || png_sig_cmp(bytes.data(), 0, kSignatureSize) != 0) {
        throw Error::atByte(
            file, 0,
            bytes.empty() ? "empty file (expected a PNG)" : "not a PNG file (no PNG signature)");
    }
    PngInput input;
    input.data = bytes.data();
    input.size = bytes.size();
    PngReader reader(input);
    int width = 0, height = 0, passes = 1;
    if (const char* failure = readHeader(reader, input, &width, &height, &passes)) {
        throw Error::atByte(file, input.pos, std::string("bad PNG: ") + failure);
    }
    std::vector<std::uint8_t> pixels(static_cast<std::size_t>(width) *
                                     static_cast<std::size_t>(height));
    if (const char* failure = readRows(reader, input, pixels.data(), width, height, passes)) {
        throw Error::atByte(file, input.pos, std::string("bad PNG: ") + failure);
    }
    return StillImage(width, height, std::move(pixels));
}

}  // namespace marq::capture
