#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "capture_test_util.h"
#include "marq/base/error.h"
#include "marq/capture/still_image.h"

namespace marq::capture {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using namespace std::string_literals;
using test::ScratchDir;
using test::writeFile;

std::vector<int> pixels(const StillImage& image) {
    const Frame frame = image.frame();
    std::vector<int> out;
    for (int y = 0; y < frame.height; ++y) {
        for (int x = 0; x < frame.width; ++x)
            out.push_back(frame.luma().data[y * frame.luma().stride + x]);
    }
    return out;
}

StillImage load(const ScratchDir& dir, const std::string& bytes) {
    return StillImage::loadPgm(writeFile(dir / "image.pgm", bytes));
}

void expectLoadError(const ScratchDir& dir, const std::string& bytes, const std::string& fragment) {
    EXPECT_THAT([&] { load(dir, bytes); }, ThrowsMessage<Error>(HasSubstr(fragment)))
        << "input: " << ::testing::PrintToString(bytes);
}

TEST(Pgm, LoadsAndViewsAsGreyFrame) {
    ScratchDir dir;
    // The first pixels look like whitespace: exactly one byte ends the header.
    const StillImage image = load(dir, std::string("P5\n3 2\n255\n") + "\n \t" + "\x00\x80\xff"s);
    EXPECT_EQ(image.width(), 3);
    EXPECT_EQ(image.height(), 2);
    EXPECT_THAT(pixels(image), ElementsAre('\n', ' ', '\t', 0, 0x80, 0xff));

    const Frame frame = image.frame();
    EXPECT_EQ(frame.format, PixelFormat::Grey);
    EXPECT_EQ(frame.planeCount, 1);
    EXPECT_EQ(frame.width, 3);
    EXPECT_EQ(frame.height, 2);
    EXPECT_EQ(frame.luma().stride, 3);
    EXPECT_EQ(frame.sequence, 0u);
    EXPECT_EQ(frame.timestampNs, 0);
    // A view, not a copy: the same pixels every time.
    EXPECT_EQ(image.frame().luma().data, frame.luma().data);
}

TEST(Pgm, CommentsAndWhitespaceAnywhereInTheHeader) {
    ScratchDir dir;
    const std::string pix = "abcdef";
    for (const std::string& header :
         {std::string("P5 3 2 255\n"), std::string("P5\t3\t2\t255\t"),
          std::string("P5\r\n3 2\r\n255\n"), std::string("P5\n# made by GIMP\n3 2\n255\n"),
          std::string("P5 # comment right after magic\n  3 #width\n#height next\n2\n255\n"),
          std::string("P5#c\n3 2 255#trailing comment is the delimiter\n")}) {
        const StillImage image = load(dir, header + pix);
        EXPECT_EQ(image.width(), 3) << header;
        EXPECT_EQ(image.height(), 2) << header;
        EXPECT_THAT(pixels(image), ElementsAreArray(std::vector<int>(pix.begin(), pix.end())))
            << header;
    }
}

TEST(Pgm, SmallMaxvalIsScaledToFullRange) {
    ScratchDir dir;
    const StillImage image = load(dir, "P5 4 1 15\n\x00\x07\x0f\x01"s);
    EXPECT_THAT(pixels(image), ElementsAre(0, 119, 255, 17));
}

TEST(Pgm, ExtraBytesAfterRasterAreIgnored) {
    ScratchDir dir;
    // netpbm allows several images in one file; the first is used.
    const StillImage image = load(dir, "P5 1 1 255\nAP5 1 1 255\nB");
    EXPECT_THAT(pixels(image), ElementsAre('A'));
}

TEST(PgmErrors, MissingFileAndDirectory) {
    ScratchDir dir;
    EXPECT_THAT([&] { StillImage::loadPgm(dir / "nope.pgm"); },
                ThrowsMessage<Error>(HasSubstr("nope.pgm: cannot open: No such file")));
    EXPECT_THAT([&] { StillImage::loadPgm(dir.path()); },
                ThrowsMessage<Error>(HasSubstr("is a directory")));
}

TEST(PgmErrors, BadMagic) {
    ScratchDir dir;
    expectLoadError(dir, "", "byte 0: empty file");
    expectLoadError(dir, "P6 1 1 255\nabc", "byte 0: not a binary PGM file (expected magic 'P5')");
    expectLoadError(dir, "P2 1 1 255\n7\n", "byte 0: plain (ASCII) PGM 'P2' is not supported");
    expectLoadError(dir, "P", "byte 0: not a binary PGM file");
    expectLoadError(dir, "P53 2 255\nabcdef", "byte 2: expected whitespace after magic 'P5'");
    expectLoadError(dir, "P5", "byte 2: expected whitespace after magic 'P5'");
}

TEST(PgmErrors, BadHeaderNumbers) {
    ScratchDir dir;
    expectLoadError(dir, "P5 x 2 255\n", "byte 3: expected width (a decimal number), found 'x'");
    expectLoadError(dir, "P5 3 -2 255\n", "byte 5: expected height (a decimal number), found '-'");
    expectLoadError(dir, "P5 0 2 255\n", "byte 3: width must be positive");
    expectLoadError(dir, "P5 3 0 255\n", "byte 5: height must be positive");
    expectLoadError(dir, "P5 99999 2 255\n", "byte 3: width is too large (limit 16384)");
    expectLoadError(dir, "P5 3x 2 255\n", "byte 4: expected whitespace after width, found 'x'");
    expectLoadError(dir, "P5 3 2 0\n", "byte 7: maxval must be 1..255");
    expectLoadError(dir, "P5 3 2\n", "byte 7: truncated: expected maxval");
    expectLoadError(dir, "P5 3 2 255", "byte 10: truncated: expected whitespace after maxval");
}

TEST(PgmErrors, SixteenBitRejected) {
    ScratchDir dir;
    expectLoadError(dir, "P5 2 1 65535\n\x00\x01\x00\x02"s,
                    "byte 7: 16-bit PGM (maxval 65535) is not supported (expected maxval 1..255)");
    expectLoadError(dir, "P5 2 1 256\n\x00\x01\x00\x02"s, "16-bit PGM (maxval 256)");
}

TEST(PgmErrors, TruncatedRaster) {
    ScratchDir dir;
    expectLoadError(dir, "P5\n3 2\n255\nabcd",
                    "image.pgm: byte 11: truncated: expected 6 bytes of pixels (3x2), 4 remain");
    expectLoadError(dir, "P5\n3 2\n255\n", "truncated: expected 6 bytes of pixels (3x2), 0 remain");
}

TEST(PgmErrors, PixelAboveMaxval) {
    ScratchDir dir;
    expectLoadError(dir, "P5 2 1 15\n\x01\x10"s, "byte 11: pixel value 16 exceeds maxval 15");
}

}  // namespace
}  // namespace marq::capture
