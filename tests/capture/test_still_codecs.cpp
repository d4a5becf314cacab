// PNG and JPEG stills (capture/replay/still_png.cpp, still_jpeg.cpp): the
// committed files of tests/data/stills/ decode to the luminance their
// content says, and bad files fail with the file's name and what is wrong.
//
// The files (made with libpng 1.6.39 and libjpeg-turbo 2.1.5):
// - rgb-4x2.png: 8-bit RGB, the pixels of kRgb4x2 below;
// - palette-trns-adam7.png: 8x8, 4-bit palette {black, white, red}, black
//   fully transparent through tRNS, Adam7 interlaced; pixel (x, y) has
//   index (x + y) % 3;
// - grey-alpha-16.png: 4x4, 16-bit grey + alpha, grey x * 20000 + y * 1000,
//   transparent on the diagonal (x == y), opaque elsewhere;
// - blocks.jpg, blocks-progressive.jpg: 16x16 RGB at quality 100 (4:2:0,
//   baseline and progressive), four flat 8x8 quadrants of red, green, blue
//   and grey 128.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "capture_test_util.h"
#include "marq/base/error.h"
#include "marq/capture/still_image.h"

namespace marq::capture {
namespace {

using test::ScratchDir;
using test::writeFile;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const std::filesystem::path kStills = std::filesystem::path(MARQ_TEST_DATA_DIR) / "stills";

std::string readBytes(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int pixelAt(const StillImage& image, int x, int y) {
    const Frame frame = image.frame();
    return frame.luma().data[y * frame.luma().stride + x];
}

// BT.601 luma of 8-bit R'G'B', the Y' a JPEG file stores.
int bt601(int r, int g, int b) {
    return static_cast<int>(std::lround(0.299 * r + 0.587 * g + 0.114 * b));
}

// Checks every pixel against expected(x, y) within tolerance grey levels.
template <typename Expected>
void expectPixels(const StillImage& image, int width, int height, int tolerance,
                  Expected expected) {
    ASSERT_EQ(image.width(), width);
    ASSERT_EQ(image.height(), height);
    const Frame frame = image.frame();
    EXPECT_EQ(frame.format, PixelFormat::Grey);
    EXPECT_EQ(frame.luma().stride, width);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            EXPECT_NEAR(pixelAt(image, x, y), expected(x, y), tolerance)
                << "pixel (" << x << ", " << y << ")";
        }
    }
}

TEST(PngStill, RgbBecomesBt601Luma) {
    constexpr int kRgb4x2[2][4][3] = {{{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}},
                                      {{0, 0, 0}, {128, 128, 128}, {10, 20, 30}, {200, 100, 50}}};
    const StillImage image = StillImage::loadPng(kStills / "rgb-4x2.png");
    // libpng's rgb_to_gray works in 15-bit fixed point: within 1 level.
    expectPixels(image, 4, 2, 1, [&](int x, int y) {
        const int* c = kRgb4x2[y][x];
        return bt601(c[0], c[1], c[2]);
    });
    EXPECT_EQ(pixelAt(image, 3, 0), 255);  // white stays white
    EXPECT_EQ(pixelAt(image, 0, 1), 0);
}

TEST(PngStill, PaletteTransparencyAndInterlacing) {
    const StillImage image = StillImage::loadPng(kStills / "palette-trns-adam7.png");
    // Transparent black is composited onto white; red is its luma.
    const int byIndex[3] = {255, 255, bt601(255, 0, 0)};
    expectPixels(image, 8, 8, 1, [&](int x, int y) { return byIndex[(x + y) % 3]; });
}

TEST(PngStill, SixteenBitGreyWithAlpha) {
    const StillImage image = StillImage::loadPng(kStills / "grey-alpha-16.png");
    expectPixels(image, 4, 4, 1, [](int x, int y) {
        if (x == y) return 255;  // transparent: white
        return static_cast<int>(std::lround((x * 20000 + y * 1000) * 255.0 / 65535.0));
    });
}

TEST(StillFormat, ChosenByExtension) {
    EXPECT_EQ(StillImage::formatOf("a/b.pgm"), StillFormat::Pgm);
    EXPECT_EQ(StillImage::formatOf("b.PNG"), StillFormat::Png);
    EXPECT_EQ(StillImage::formatOf("c.jpg"), StillFormat::Jpeg);
    EXPECT_EQ(StillImage::formatOf("c.Jpeg"), StillFormat::Jpeg);
    EXPECT_EQ(StillImage::formatOf("d.y4m"), std::nullopt);
    EXPECT_EQ(StillImage::formatOf("png"), std::nullopt);
    const StillImage image = StillImage::load(kStills / "rgb-4x2.png");
    EXPECT_EQ(image.width(), 4);
    EXPECT_THAT([] { StillImage::load("picture.gif"); },
                ThrowsMessage<Error>(AllOf(HasSubstr("picture.gif"),
                                           HasSubstr("expected .pgm, .png, .jpg or .jpeg"))));
}

void expectPngError(const ScratchDir& dir, const std::string& bytes, const std::string& fragment) {
    const auto file = writeFile(dir / "bad.png", bytes);
    EXPECT_THAT([&] { StillImage::loadPng(file); },
                ThrowsMessage<Error>(AllOf(HasSubstr(file.string() + ": "), HasSubstr(fragment))));
}

// The good file with the 4-byte big-endian value at `offset` replaced and
// the IHDR chunk's CRC (bytes 29..32) recomputed, so that libpng reads the
// value instead of stopping at the CRC.
std::string withIhdrValue(std::string png, std::size_t offset, std::uint32_t value) {
    for (int i = 0; i < 4; ++i) png[offset + i] = static_cast<char>(value >> (24 - 8 * i));
    const auto* chunk = reinterpret_cast<const Bytef*>(png.data() + 12);  // "IHDR" + 13 bytes
    const auto crc = static_cast<std::uint32_t>(crc32(0, chunk, 17));
    for (int i = 0; i < 4; ++i) png[29 + i] = static_cast<char>(crc >> (24 - 8 * i));
    return png;
}

TEST(PngStillErrors, NamesTheFileAndWhatIsWrong) {
    ScratchDir dir;
    const std::string good = readBytes(kStills / "rgb-4x2.png");
    ASSERT_GT(good.size(), 60u);
    expectPngError(dir, "", "byte 0: empty file (expected a PNG)");
    expectPngError(dir, "GIF89a....", "byte 0: not a PNG file (no PNG signature)");
    expectPngError(dir, good.substr(0, 20), "bad PNG: truncated: the file ends inside a chunk");
    expectPngError(dir, good.substr(0, good.size() - 30), "bad PNG: ");
    std::string badCrc = good;
    badCrc[20] ^= 0x01;  // a byte of IHDR's height
    expectPngError(dir, badCrc, "bad PNG: IHDR: CRC error");
    expectPngError(dir, withIhdrValue(good, 16, 20000), "bad PNG: ");
    expectPngError(dir, withIhdrValue(good, 16, 0), "bad PNG: ");
    // The image data of a 4x2 picture cannot fill 4x3.
    expectPngError(dir, withIhdrValue(good, 20, 3), "bad PNG: ");
}

#ifdef MARQ_WITH_JPEG

TEST(JpegStill, FlatBlocksDecodeToTheirLuma) {
    ASSERT_TRUE(StillImage::jpegSupported());
    const int quadrants[4] = {bt601(255, 0, 0), bt601(0, 255, 0), bt601(0, 0, 255), 128};
    for (const char* name : {"blocks.jpg", "blocks-progressive.jpg"}) {
        SCOPED_TRACE(name);
        const StillImage image = StillImage::loadJpeg(kStills / name);
        // Quality 100 quantises the flat blocks' DC by 1; the encoder's
        // RGB->YCbCr and the IDCT round once each: within 2 levels.
        expectPixels(image, 16, 16, 2,
                     [&](int x, int y) { return quadrants[(y / 8) * 2 + x / 8]; });
    }
}

void expectJpegError(const ScratchDir& dir, const std::string& bytes, const std::string& fragment) {
    const auto file = writeFile(dir / "bad.jpg", bytes);
    EXPECT_THAT([&] { StillImage::loadJpeg(file); },
                ThrowsMessage<Error>(AllOf(HasSubstr(file.string() + ": "), HasSubstr(fragment))));
}

TEST(JpegStillErrors, NamesTheFileAndWhatIsWrong) {
    ScratchDir dir;
    const std::string good = readBytes(kStills / "blocks.jpg");
    ASSERT_GT(good.size(), 400u);
    expectJpegError(dir, "", "byte 0: empty file (expected a JPEG)");
    expectJpegError(dir, "\x89PNG\r\n", "byte 0: not a JPEG file (no start-of-image marker FF D8)");
    expectJpegError(dir, good.substr(0, 100), "bad JPEG: ");
    // Cut inside the entropy-coded data: libjpeg would pad with grey.
    expectJpegError(dir, good.substr(0, good.size() - 100), "bad JPEG: Premature end of JPEG file");
    std::string garbled = good;
    for (std::size_t i = garbled.size() - 200; i < garbled.size() - 2; ++i) garbled[i] = '\xff';
    expectJpegError(dir, garbled, "bad JPEG: ");
}

#else

TEST(JpegStill, RefusedByName) {
    EXPECT_FALSE(StillImage::jpegSupported());
    EXPECT_THAT([] { StillImage::loadJpeg(kStills / "blocks.jpg"); },
                ThrowsMessage<Error>(HasSubstr("blocks.jpg: JPEG is not supported by this build")));
}

#endif

}  // namespace
}  // namespace marq::capture
