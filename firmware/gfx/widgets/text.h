#pragma once
/// \file
/// Anti-aliased text with FreeType: one face per pixel size, glyphs rendered
/// once into a cache (warmed when a UI is loaded), UTF-8 input.

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "marq/gfx/canvas.h"

namespace marq::gfx::ui {

/// The next code point of UTF-8 text at `index` (advanced past it); U+FFFD
/// for a malformed sequence (one byte is consumed).
char32_t nextCodePoint(std::string_view text, std::size_t& index);

struct Glyph {
    int left = 0;  ///< from the pen to the bitmap's left column
    int top = 0;   ///< from the baseline up to the bitmap's top row
    int width = 0, height = 0;
    long advance26 = 0;  ///< pen advance, 26.6 fixed point (1/64 pixel)
    std::uint32_t glyphIndex = 0;
    std::size_t offset = 0;  ///< first coverage byte in the face's pool
};

class FontFace {
public:
    /// Throws marq::Error naming the file when FreeType cannot open it.
    FontFace(void* library, const std::filesystem::path& file, int pixelSize);
    ~FontFace();
    FontFace(const FontFace&) = delete;
    FontFace& operator=(const FontFace&) = delete;

    int pixelSize() const { return pixelSize_; }
    int ascender() const { return ascender_; }    ///< pixels above the baseline
    int descender() const { return descender_; }  ///< pixels below (positive)
    int lineHeight() const { return lineHeight_; }

    /// Renders every code point of the text into the cache now, so drawing
    /// it later allocates nothing.
    void warm(std::string_view utf8);
    /// Glyphs rendered after the last warm() call (each one allocated).
    std::size_t lateGlyphs() const { return lateGlyphs_; }

    const Glyph& glyph(char32_t codePoint);
    const std::uint8_t* coverage(const Glyph& g) const { return pool_.data() + g.offset; }
    /// Kerning between two glyph indices, 26.6.
    long kerning26(std::uint32_t left, std::uint32_t right) const;

    /// Pen advance of the whole text in pixels (rounded), kerning included.
    int advanceWidth(std::string_view utf8);
    /// The bounding box draw() would ink, without drawing.
    Rect measureInk(int x, int baseline, std::string_view utf8);
    /// Draws with the pen starting at x on the baseline; returns the ink's
    /// bounding box (empty for blank text).
    Rect draw(Layer& layer, int x, int baseline, std::string_view utf8, Argb32 color);

private:
    const Glyph& load(char32_t codePoint);

    void* face_ = nullptr;  // FT_Face; kept opaque so FreeType stays private
    std::filesystem::path file_;
    int pixelSize_;
    int ascender_ = 0, descender_ = 0, lineHeight_ = 0;
    bool kerning_ = false;
    std::array<int, 128> ascii_{};  ///< index + 1 into glyphs_, 0 = not cached
    std::unordered_map<char32_t, std::size_t> others_;
    std::vector<Glyph> glyphs_;
    std::vector<std::uint8_t> pool_;
    bool warming_ = false;
    std::size_t lateGlyphs_ = 0;
};

/// One font file at any number of sizes.
class Fonts {
public:
    /// Throws marq::Error naming the path when the file is missing or is no
    /// font FreeType reads.
    explicit Fonts(const std::filesystem::path& file);
    ~Fonts();
    Fonts(const Fonts&) = delete;
    Fonts& operator=(const Fonts&) = delete;

    const std::filesystem::path& file() const { return file_; }
    /// The face at this pixel size (made on first use).
    FontFace& at(int pixelSize);
    /// FontFace::lateGlyphs() summed over every size.
    std::size_t lateGlyphs() const;

private:
    void* library_ = nullptr;  // FT_Library
    std::filesystem::path file_;
    std::map<int, std::unique_ptr<FontFace>> faces_;
};

}  // namespace marq::gfx::ui
