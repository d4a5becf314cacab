// FreeType text in the widget layer: the ink a string leaves on the layer
// is exactly what FreeType's own glyph bitmaps and metrics say.
#include <ft2build.h>
#include FT_FREETYPE_H
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "marq/base/error.h"
#include "marq/gfx/ui.h"
#include "widgets/text.h"

namespace marq::gfx::ui {
namespace {

const std::filesystem::path kFont{std::string(kDefaultFont)};

struct Ink {
    Rect box;
    long sum = 0;  ///< alpha summed over the layer
    long pixels = 0;
};

Ink inkOf(const Layer& layer) {
    Ink ink;
    for (int y = 0; y < layer.height(); ++y) {
        for (int x = 0; x < layer.width(); ++x) {
            const std::uint32_t a = layer.pixel(x, y) >> 24;
            if (a == 0) continue;
            ink.sum += a;
            ++ink.pixels;
            ink.box = ink.box.united({x, y, 1, 1});
        }
    }
    return ink;
}

/// The same string laid out with FreeType directly: pen in 26.6, kerning,
/// each bitmap at round(pen) + bitmap_left, baseline - bitmap_top.
Ink freetypeInk(const std::string& utf8, int pixelSize, int x, int baseline, long& advance26) {
    FT_Library library = nullptr;
    FT_Face face = nullptr;
    EXPECT_EQ(FT_Init_FreeType(&library), 0);
    EXPECT_EQ(FT_New_Face(library, kFont.c_str(), 0, &face), 0);
    EXPECT_EQ(FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(pixelSize)), 0);
    Ink ink;
    long pen = x * 64L;
    FT_UInt previous = 0;
    for (std::size_t i = 0; i < utf8.size();) {
        const FT_UInt index = FT_Get_Char_Index(face, nextCodePoint(utf8, i));
        if (FT_HAS_KERNING(face) && previous != 0 && index != 0) {
            FT_Vector delta{};
            FT_Get_Kerning(face, previous, index, FT_KERNING_DEFAULT, &delta);
            pen += delta.x;
        }
        previous = index;
        EXPECT_EQ(FT_Load_Glyph(face, index, FT_LOAD_DEFAULT), 0);
        EXPECT_EQ(FT_Render_Glyph(face->glyph, FT_RENDER_MODE_NORMAL), 0);
        const FT_Bitmap& b = face->glyph->bitmap;
        const int left = static_cast<int>((pen + 32) >> 6) + face->glyph->bitmap_left;
        const int top = baseline - face->glyph->bitmap_top;
        for (unsigned r = 0; r < b.rows; ++r) {
            for (unsigned c = 0; c < b.width; ++c) {
                const unsigned char v = b.buffer[static_cast<long>(r) * b.pitch + c];
                if (v == 0) continue;
                ink.sum += v;
                ink.box =
                    ink.box.united({left + static_cast<int>(c), top + static_cast<int>(r), 1, 1});
            }
        }
        pen += face->glyph->advance.x;
    }
    advance26 = pen - x * 64L;
    FT_Done_Face(face);
    FT_Done_FreeType(library);
    return ink;
}

TEST(Text, Utf8IsDecodedAndMalformedBytesBecomeReplacements) {
    const std::string text = "A\xC3\x84\xE2\x82\xAC\xF0\x9F\x98\x80\xC3(\xE0\x80\xAF";
    std::size_t i = 0;
    std::vector<char32_t> out;
    while (i < text.size()) out.push_back(nextCodePoint(text, i));
    // A, Ä, €, 😀, a lone lead byte, '(', an overlong '/' (3 bytes refused one by one).
    ASSERT_GE(out.size(), 6U);
    EXPECT_EQ(out[0], U'A');
    EXPECT_EQ(out[1], U'\u00C4');
    EXPECT_EQ(out[2], U'\u20AC');
    EXPECT_EQ(out[3], U'\U0001F600');
    EXPECT_EQ(out[4], U'\uFFFD');
    EXPECT_EQ(out[5], U'(');
    EXPECT_EQ(out[6], U'\uFFFD');
}

TEST(Text, InkAndBoundingBoxAreFreeTypes) {
    Fonts fonts(kFont);
    for (const std::string text : {"Marq", "Hotspot 7: Mandora", "\xC3\x84pfel \xE2\x82\xAC 12"}) {
        for (const int size : {10, 16, 28}) {
            Layer layer(400, 80);
            FontFace& face = fonts.at(size);
            const Rect drawnBox = face.draw(layer, 10, 50, text, argb(255, 255, 255, 255));
            long advance26 = 0;
            const Ink expected = freetypeInk(text, size, 10, 50, advance26);
            const Ink got = inkOf(layer);
            EXPECT_EQ(got.box, expected.box) << text << " at " << size;
            EXPECT_EQ(drawnBox, got.box) << text;
            EXPECT_EQ(face.measureInk(10, 50, text), got.box) << text;
            // Glyph bitmaps may overlap by a pixel (kerning); the blend then
            // saturates a little below the plain sum.
            EXPECT_LE(got.sum, expected.sum);
            EXPECT_GE(got.sum, expected.sum * 98 / 100) << text << " at " << size;
            EXPECT_EQ(face.advanceWidth(text), static_cast<int>((advance26 + 32) >> 6));
            // Anti-aliased: partial coverage at the edges, not a 1-bit mask.
            long partial = 0;
            for (int y = 0; y < layer.height(); ++y) {
                for (int x = 0; x < layer.width(); ++x) {
                    const auto a = layer.pixel(x, y) >> 24;
                    partial += a > 0 && a < 255;
                }
            }
            EXPECT_GT(partial, got.pixels / 5) << text;
        }
    }
}

TEST(Text, DifferentStringsDiffer) {
    Fonts fonts(kFont);
    FontFace& face = fonts.at(16);
    Layer a(200, 40);
    Layer b(200, 40);
    face.draw(a, 4, 28, "Hallo", argb(255, 255, 255, 255));
    face.draw(b, 4, 28, "Hello", argb(255, 255, 255, 255));
    long differing = 0;
    for (int y = 0; y < 40; ++y) {
        for (int x = 0; x < 200; ++x) differing += a.pixel(x, y) != b.pixel(x, y);
    }
    EXPECT_GT(differing, 20);
    // A non-ASCII glyph is the font's, not the replacement box.
    Layer euro(60, 40);
    Layer replacement(60, 40);
    face.draw(euro, 4, 28, "\xE2\x82\xAC", argb(255, 255, 255, 255));
    face.draw(replacement, 4, 28, "\xEF\xBF\xBD", argb(255, 255, 255, 255));
    EXPECT_NE(inkOf(euro).sum, inkOf(replacement).sum);
    EXPECT_GT(inkOf(euro).pixels, 20);
}

TEST(Text, ColourAndAlphaAreApplied) {
    Fonts fonts(kFont);
    Layer layer(100, 40);
    fonts.at(20).draw(layer, 2, 30, "I", argb(128, 255, 0, 0));
    // The stem of an I is fully covered: half-transparent red, premultiplied.
    std::uint32_t darkest = 0;
    for (int y = 0; y < 40; ++y) {
        for (int x = 0; x < 100; ++x) darkest = std::max(darkest, layer.pixel(x, y));
    }
    EXPECT_EQ(darkest, 0x80800000U);
}

TEST(Text, AMissingFontNamesThePath) {
    try {
        Fonts fonts("/nonexistent/fonts/Missing.ttf");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/fonts/Missing.ttf"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
    }
    const std::filesystem::path notAFont =
        std::filesystem::path(MARQ_TEST_DATA_DIR) / "ui" / "handheld.xml";
    try {
        Fonts fonts(notAFont);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(notAFont.string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not a font file"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace marq::gfx::ui
