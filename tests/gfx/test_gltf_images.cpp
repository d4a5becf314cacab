// The images of glTF files (gfx/scene/gltf_images.h): the size is read from
// the PNG or JPEG header and checked before anything is decoded; PNGs decode
// through libpng to the very bytes tinygltf's stb_image loader gave (every
// colour type, bit depth below 16, tRNS, Adam7); refusals name the file, the
// image and what was expected.
#include <gtest/gtest.h>
#include <png.h>
#include <tiny_gltf.h>

#include <csetjmp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "scene/gltf_content.h"
#include "scene/gltf_images.h"
#include "support/base64.h"
#include "support/scratch_dir.h"

namespace marq::gfx::scene {
namespace {

const std::filesystem::path kScenes = std::filesystem::path(MARQ_TEST_DATA_DIR) / "scenes";

using marq::testing::base64;

/// What a PNG holds, for the writer below.
struct PngSpec {
    const char* what;
    int colourType;
    int bitDepth;
    bool interlaced = false;
    bool transparency = false;  ///< a tRNS chunk
};

void appendBytes(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + length);
}

void noFlush(png_structp) {}

/// A 7 x 5 PNG (odd sizes exercise Adam7's partial passes) whose samples
/// run through every value the bit depth has, written by libpng. Returns
/// the file's bytes, empty when libpng refused.
std::vector<std::uint8_t> writePng(const PngSpec& spec) {
    constexpr int kWidth = 7;
    constexpr int kHeight = 5;
    std::vector<std::uint8_t> out;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    const int channels = spec.colourType == PNG_COLOR_TYPE_GRAY         ? 1
                         : spec.colourType == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                         : spec.colourType == PNG_COLOR_TYPE_RGB        ? 3
                         : spec.colourType == PNG_COLOR_TYPE_RGBA       ? 4
                                                                        : 1;
    const int levels = 1 << spec.bitDepth;
    // Packed rows: samples of bitDepth bits, most significant first.
    const std::size_t rowBytes =
        (static_cast<std::size_t>(kWidth) * channels * spec.bitDepth + 7) / 8;
    std::vector<std::uint8_t> pixels(rowBytes * kHeight, 0);
    for (int y = 0; y < kHeight; ++y) {
        for (int s = 0; s < kWidth * channels; ++s) {
            const int value = (s * 37 + y * 11) % levels;
            const int bit = s * spec.bitDepth;
            pixels[y * rowBytes + bit / 8] |=
                static_cast<std::uint8_t>(value << (8 - spec.bitDepth - bit % 8));
        }
    }
    std::vector<png_bytep> rows(kHeight);
    for (int y = 0; y < kHeight; ++y) rows[y] = pixels.data() + y * rowBytes;
    png_color palette[256];
    png_byte alphas[256];
    for (int i = 0; i < 256; ++i) {
        palette[i] = {static_cast<png_byte>(i * 7), static_cast<png_byte>(255 - i),
                      static_cast<png_byte>(i * 3)};
        alphas[i] = static_cast<png_byte>(i * 5);
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return {};
    }
    png_set_write_fn(png, &out, appendBytes, noFlush);
    png_set_IHDR(png, info, kWidth, kHeight, spec.bitDepth, spec.colourType,
                 spec.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (spec.colourType == PNG_COLOR_TYPE_PALETTE) png_set_PLTE(png, info, palette, levels);
    if (spec.transparency) {
        // Palette: an alpha per entry (the first 3); grey and RGB: the
        // colour of the first pixel is transparent.
        png_color_16 key{};
        key.gray = static_cast<png_uint_16>(11 % levels);
        key.red = 0;
        key.green = static_cast<png_uint_16>(37 % levels);
        key.blue = static_cast<png_uint_16>(74 % levels);
        png_set_tRNS(png, info, alphas, spec.colourType == PNG_COLOR_TYPE_PALETTE ? 3 : 0, &key);
    }
    png_write_info(png, info);
    png_write_image(png, rows.data());
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return out;
}

/// tinygltf's default loader (stb_image), the reference the PNGs decode to.
tinygltf::Image decodedByStb(const std::vector<std::uint8_t>& bytes) {
    tinygltf::Image image;
    std::string err;
    std::string warn;
    EXPECT_TRUE(tinygltf::LoadImageData(&image, 0, &err, &warn, 0, 0, bytes.data(),
                                        static_cast<int>(bytes.size()), nullptr))
        << err;
    return image;
}

std::vector<std::uint8_t> fileBytes(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A 7 x 5 PNG whose IHDR was changed to say `width` x `height` and
/// `bitDepth` (its CRC no longer matches: the header check comes first).
std::vector<std::uint8_t> pngHeaderSaying(std::uint32_t width, std::uint32_t height,
                                          int bitDepth = 8) {
    std::vector<std::uint8_t> bytes = writePng({"rgba", PNG_COLOR_TYPE_RGBA, 8});
    for (int i = 0; i < 4; ++i) {
        bytes[16 + i] = static_cast<std::uint8_t>(width >> (24 - 8 * i));
        bytes[20 + i] = static_cast<std::uint8_t>(height >> (24 - 8 * i));
    }
    bytes[24] = static_cast<std::uint8_t>(bitDepth);
    return bytes;
}

std::string headerError(const std::vector<std::uint8_t>& bytes) {
    try {
        (void)readImageHeader(bytes);
    } catch (const Error& e) {
        return e.what();
    }
    return "(accepted)";
}

/// A glTF file of one image: as a data URI, or (`viewLength` >= 0) in a
/// buffer view of that length over a buffer holding `bytes`.
std::filesystem::path gltfWithImage(const std::string& name, const std::vector<std::uint8_t>& bytes,
                                    long viewLength = -1) {
    std::string json = R"({"asset":{"version":"2.0"},)";
    if (viewLength < 0) {
        json +=
            R"("images":[{"name":"art","uri":"data:image/png;base64,)" + base64(bytes) + R"("}]})";
    } else {
        json += R"("buffers":[{"byteLength":)" + std::to_string(bytes.size()) +
                R"(,"uri":"data:application/octet-stream;base64,)" + base64(bytes) +
                R"("}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)" +
                std::to_string(viewLength) +
                R"(}],"images":[{"name":"art","bufferView":0,"mimeType":"image/png"}]})";
    }
    const auto dir = marq::testing::scratchDirectory() / "marq_gltf_images";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / name) << json;
    return dir / name;
}

std::string loadError(const std::filesystem::path& file) {
    try {
        (void)GltfContent::load(file);
    } catch (const Error& e) {
        return e.what();
    }
    return "(accepted)";
}

TEST(GltfImages, PngsDecodeToWhatStbImageGave) {
    const PngSpec specs[] = {
        {"grey 1-bit", PNG_COLOR_TYPE_GRAY, 1},
        {"grey 2-bit", PNG_COLOR_TYPE_GRAY, 2},
        {"grey 4-bit", PNG_COLOR_TYPE_GRAY, 4},
        {"grey 8-bit", PNG_COLOR_TYPE_GRAY, 8},
        {"grey 4-bit, tRNS", PNG_COLOR_TYPE_GRAY, 4, false, true},
        {"grey 8-bit, tRNS", PNG_COLOR_TYPE_GRAY, 8, false, true},
        {"palette 2-bit", PNG_COLOR_TYPE_PALETTE, 2},
        {"palette 8-bit, tRNS", PNG_COLOR_TYPE_PALETTE, 8, false, true},
        {"grey + alpha", PNG_COLOR_TYPE_GRAY_ALPHA, 8},
        {"RGB", PNG_COLOR_TYPE_RGB, 8},
        {"RGB, tRNS", PNG_COLOR_TYPE_RGB, 8, false, true},
        {"RGBA", PNG_COLOR_TYPE_RGBA, 8},
        {"RGBA, Adam7", PNG_COLOR_TYPE_RGBA, 8, true},
        {"palette 4-bit, Adam7, tRNS", PNG_COLOR_TYPE_PALETTE, 4, true, true},
    };
    for (const PngSpec& spec : specs) {
        SCOPED_TRACE(spec.what);
        const std::vector<std::uint8_t> bytes = writePng(spec);
        ASSERT_FALSE(bytes.empty());
        const ImageHeader header = readImageHeader(bytes);
        EXPECT_EQ(header.format, ImageFormat::Png);
        EXPECT_EQ(header.width, 7);
        EXPECT_EQ(header.height, 5);
        const RgbaImage ours = decodePng(bytes, header);
        const tinygltf::Image stb = decodedByStb(bytes);
        ASSERT_EQ(stb.component, 4);
        ASSERT_EQ(stb.bits, 8);
        EXPECT_EQ(ours.width, stb.width);
        EXPECT_EQ(ours.height, stb.height);
        EXPECT_EQ(ours.rgba, stb.image);
    }
}

TEST(GltfImages, TheSizeIsCheckedBeforeDecoding) {
    EXPECT_EQ(headerError(pngHeaderSaying(100000, 4)),
              "the PNG header says 100000 x 4 pixels; textures may be 1..4096 pixels a side");
    EXPECT_EQ(headerError(pngHeaderSaying(4, 4097)),
              "the PNG header says 4 x 4097 pixels; textures may be 1..4096 pixels a side");
    EXPECT_EQ(headerError(pngHeaderSaying(0, 4)),
              "the PNG header says 0 x 4 pixels; textures may be 1..4096 pixels a side");
    const ImageHeader largest = readImageHeader(pngHeaderSaying(4096, 4096));
    EXPECT_EQ(largest.width, 4096);
    EXPECT_EQ(largest.height, 4096);
    EXPECT_EQ(headerError(pngHeaderSaying(4, 4, 16)),
              "the PNG has 16 bits per channel; textures take 8 (export it with 8-bit channels)");
    std::vector<std::uint8_t> truncated = writePng({"rgba", PNG_COLOR_TYPE_RGBA, 8});
    truncated.resize(20);
    EXPECT_EQ(headerError(truncated),
              "the PNG ends at byte 20, inside its header (IHDR ends at byte 29)");
    EXPECT_EQ(headerError({'G', 'I', 'F', '8', '9', 'a', 1, 0}),
              "neither a PNG nor a JPEG (the first bytes are 47 49 46 38 39 61 01 00): glTF 2.0 "
              "images are image/png or image/jpeg");
}

// A baseline JPEG of 16 x 8 (libjpeg, quality 95: red left, green right).
TEST(GltfImages, JpegHeadersAreReadUpToTheFrameHeader) {
    const std::vector<std::uint8_t> jpeg = fileBytes(kScenes / "red_green.jpg");
    ASSERT_GT(jpeg.size(), 100U);
    const ImageHeader header = readImageHeader(jpeg);
    EXPECT_EQ(header.format, ImageFormat::Jpeg);
    EXPECT_EQ(header.width, 16);
    EXPECT_EQ(header.height, 8);
    // SOI, an APP0 of 4 bytes, fill bytes, SOF0: 8-bit, 5000 rows of 10.
    const std::vector<std::uint8_t> tall = {0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x04, 0x00, 0x00,
                                            0xFF, 0xFF, 0xC0, 0x00, 0x0B, 0x08, 0x13, 0x88,
                                            0x00, 0x0A, 0x01, 0x01, 0x11, 0x00};
    EXPECT_EQ(headerError(tall),
              "the JPEG header says 10 x 5000 pixels; textures may be 1..4096 pixels a side");
    const std::vector<std::uint8_t> twelveBit = {0xFF, 0xD8, 0xFF, 0xC1, 0x00, 0x0B, 0x0C, 0x00,
                                                 0x08, 0x00, 0x08, 0x01, 0x01, 0x11, 0x00};
    EXPECT_EQ(headerError(twelveBit), "the JPEG has 12-bit samples; textures take 8");
    const std::vector<std::uint8_t> scanFirst = {0xFF, 0xD8, 0xFF, 0xDA, 0x00, 0x02};
    EXPECT_EQ(headerError(scanFirst), "the JPEG has no frame header (SOF) before its scan (SOS)");
    const std::vector<std::uint8_t> longSegment = {0xFF, 0xD8, 0xFF, 0xE1, 0x40, 0x00, 0x00};
    EXPECT_EQ(headerError(longSegment),
              "the JPEG's segment at byte 2 says 16384 bytes; the file has 3 left");
    EXPECT_EQ(headerError({0xFF, 0xD8, 0x00}),
              "the JPEG has byte 00 at 2 where a marker (ff xx) belongs");
}

// Valid files load as before: the box's 4 x 4 PNG, and a JPEG (through
// stb_image's JPEG decoder once its header passed).
TEST(GltfImages, TexturesOfValidFilesLoad) {
    const auto box = GltfContent::load(kScenes / "box.gltf");
    ASSERT_EQ(box->textures().size(), 1U);
    EXPECT_EQ(box->textures()[0].texels[0], 0xFFFF0000U);

    const std::vector<std::uint8_t> jpeg = fileBytes(kScenes / "red_green.jpg");
    const auto content = GltfContent::load(gltfWithImage("jpeg.gltf", jpeg));
    ASSERT_EQ(content->textures().size(), 1U);
    const Texture& t = content->textures()[0];
    ASSERT_EQ(t.width, 16);
    ASSERT_EQ(t.height, 8);
    const tinygltf::Image stb = decodedByStb(jpeg);
    for (int i = 0; i < 16 * 8; ++i) {
        const std::uint8_t* p = &stb.image[static_cast<std::size_t>(i) * 4];
        EXPECT_EQ(t.texels[i],
                  (0xFFU << 24) | (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2])
            << i;
    }
    // JPEG's lossy red and green, within its rounding.
    EXPECT_GT((t.texels[0] >> 16) & 0xFF, 240U);
    EXPECT_LT((t.texels[0] >> 8) & 0xFF, 16U);
    EXPECT_GT((t.texels[15] >> 8) & 0xFF, 240U);
}

TEST(GltfImages, RefusalsNameTheFileTheImageAndTheLimit) {
    const auto huge = gltfWithImage("huge.gltf", pngHeaderSaying(100000, 4));
    EXPECT_EQ(loadError(huge), huge.string() +
                                   ": not a readable glTF 2.0 file: image 0 \"art\": the PNG "
                                   "header says 100000 x 4 pixels; textures may be 1..4096 "
                                   "pixels a side");
    const auto gif = gltfWithImage("gif.gltf", {'G', 'I', 'F', '8', '9', 'a', 1, 0, 1, 0});
    EXPECT_NE(loadError(gif).find(": image 0 \"art\": neither a PNG nor a JPEG"), std::string::npos)
        << loadError(gif);
}

// tinygltf 2.7 hands the loader a buffer view's bytes without checking that
// the view lies inside its buffer; stb_image would have read past its end.
TEST(GltfImages, AnImageViewPastItsBufferIsRefused) {
    const std::vector<std::uint8_t> png = writePng({"rgba", PNG_COLOR_TYPE_RGBA, 8});
    const auto inside = gltfWithImage("view_inside.gltf", png, static_cast<long>(png.size()));
    ASSERT_EQ(GltfContent::load(inside)->textures().size(), 1U);
    const auto past = gltfWithImage("view_past.gltf", png, 100000);
    EXPECT_NE(loadError(past).find(": image 0 \"art\": buffer view 0 (bytes 0 + 100000) lies "
                                   "outside buffer 0 (" +
                                   std::to_string(png.size()) + " bytes)"),
              std::string::npos)
        << loadError(past);
}

}  // namespace
}  // namespace marq::gfx::scene
