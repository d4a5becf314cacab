#include "widgets/text.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <system_error>

#include "marq/base/error.h"

namespace marq::gfx::ui {
namespace {

constexpr char32_t kReplacement = 0xFFFD;

FT_Face asFace(void* face) { return static_cast<FT_Face>(face); }

std::string freetypeError(FT_Error error) {
    // FreeType builds without FT_Error_String's table by default; the
    // common cases are named here.
    switch (error) {
        case FT_Err_Cannot_Open_Resource: return "cannot open the file";
        case FT_Err_Unknown_File_Format: return "not a font file FreeType reads";
        case FT_Err_Invalid_File_Format: return "a broken font file";
        case FT_Err_Out_Of_Memory: return "out of memory";
        default: return "FreeType error " + std::to_string(error);
    }
}

}  // namespace

char32_t nextCodePoint(std::string_view text, std::size_t& index) {
    const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
    const unsigned char lead = byte(index);
    int length = 0;
    char32_t cp = 0;
    if (lead < 0x80) {
        ++index;
        return lead;
    }
    if ((lead & 0xE0) == 0xC0) {
        length = 2;
        cp = lead & 0x1FU;
    } else if ((lead & 0xF0) == 0xE0) {
        length = 3;
        cp = lead & 0x0FU;
    } else if ((lead & 0xF8) == 0xF0) {
        length = 4;
        cp = lead & 0x07U;
    } else {
        ++index;
        return kReplacement;
    }
    if (index + static_cast<std::size_t>(length) > text.size()) {
        ++index;
        return kReplacement;
    }
    for (int i = 1; i < length; ++i) {
        const unsigned char next = byte(index + static_cast<std::size_t>(i));
        if ((next & 0xC0) != 0x80) {
            ++index;
            return kReplacement;
        }
        cp = (cp << 6) | (next & 0x3FU);
    }
    // Overlong forms, surrogates and values past U+10FFFF are malformed.
    constexpr std::array<char32_t, 5> kMinimum = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMinimum[static_cast<std::size_t>(length)] || cp > 0x10FFFF ||
        (cp >= 0xD800 && cp <= 0xDFFF)) {
        ++index;
        return kReplacement;
    }
    index += static_cast<std::size_t>(length);
    return cp;
}

FontFace::FontFace(void* library, const std::filesystem::path& file, int pixelSize)
    : file_(file), pixelSize_(pixelSize) {
    FT_Face face = nullptr;
    const FT_Error opened = FT_New_Face(static_cast<FT_Library>(library), file.c_str(), 0, &face);
    if (opened != 0) throw Error::inFile(file, "cannot load the font: " + freetypeError(opened));
    face_ = face;
    const FT_Error sized = FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(pixelSize));
    if (sized != 0) {
        FT_Done_Face(face);
        throw Error::inFile(file, "cannot use the font at " + std::to_string(pixelSize) +
                                      " pixels: " + freetypeError(sized));
    }
    ascender_ = static_cast<int>((face->size->metrics.ascender + 63) >> 6);
    descender_ = static_cast<int>((-face->size->metrics.descender + 63) >> 6);
    lineHeight_ = static_cast<int>((face->size->metrics.height + 63) >> 6);
    kerning_ = FT_HAS_KERNING(face);
    // Printable ASCII and Latin-1 always; anything else is warmed by the
    // UI's strings.
    warming_ = true;
    for (char32_t c = 0x20; c < 0x7F; ++c) load(c);
    for (char32_t c = 0xA0; c <= 0xFF; ++c) load(c);
    load(kReplacement);
    warming_ = false;
}

FontFace::~FontFace() {
    if (face_ != nullptr) FT_Done_Face(asFace(face_));
}

void FontFace::warm(std::string_view utf8) {
    warming_ = true;
    for (std::size_t i = 0; i < utf8.size();) glyph(nextCodePoint(utf8, i));
    warming_ = false;
}

const Glyph& FontFace::glyph(char32_t codePoint) {
    if (codePoint < ascii_.size()) {
        const int slot = ascii_[codePoint];
        if (slot > 0) return glyphs_[static_cast<std::size_t>(slot - 1)];
    } else {
        const auto found = others_.find(codePoint);
        if (found != others_.end()) return glyphs_[found->second];
    }
    return load(codePoint);
}

const Glyph& FontFace::load(char32_t codePoint) {
    FT_Face face = asFace(face_);
    const FT_UInt index = FT_Get_Char_Index(face, codePoint);
    Glyph g;
    g.glyphIndex = index;
    // Index 0 is the font's "missing glyph" box; drawing it shows the gap.
    if (FT_Load_Glyph(face, index, FT_LOAD_DEFAULT) == 0 &&
        FT_Render_Glyph(face->glyph, FT_RENDER_MODE_NORMAL) == 0) {
        const FT_Bitmap& bitmap = face->glyph->bitmap;
        g.left = face->glyph->bitmap_left;
        g.top = face->glyph->bitmap_top;
        g.width = static_cast<int>(bitmap.width);
        g.height = static_cast<int>(bitmap.rows);
        g.advance26 = face->glyph->advance.x;
        g.offset = pool_.size();
        for (int row = 0; row < g.height; ++row) {
            const unsigned char* src =
                bitmap.buffer + static_cast<std::ptrdiff_t>(row) * bitmap.pitch;
            pool_.insert(pool_.end(), src, src + g.width);
        }
    }
    if (!warming_) ++lateGlyphs_;
    glyphs_.push_back(g);
    if (codePoint < ascii_.size()) {
        ascii_[codePoint] = static_cast<int>(glyphs_.size());
    } else {
        others_[codePoint] = glyphs_.size() - 1;
    }
    return glyphs_.back();
}

long FontFace::kerning26(std::uint32_t left, std::uint32_t right) const {
    if (!kerning_ || left == 0 || right == 0) return 0;
    FT_Vector delta{};
    if (FT_Get_Kerning(asFace(face_), left, right, FT_KERNING_DEFAULT, &delta) != 0) return 0;
    return delta.x;
}

int FontFace::advanceWidth(std::string_view utf8) {
    long pen = 0;
    std::uint32_t previous = 0;
    for (std::size_t i = 0; i < utf8.size();) {
        const Glyph& g = glyph(nextCodePoint(utf8, i));
        pen += kerning26(previous, g.glyphIndex) + g.advance26;
        previous = g.glyphIndex;
    }
    return static_cast<int>((pen + 32) >> 6);
}

Rect FontFace::measureInk(int x, int baseline, std::string_view utf8) {
    long pen = static_cast<long>(x) * 64;
    std::uint32_t previous = 0;
    Rect ink;
    for (std::size_t i = 0; i < utf8.size();) {
        const Glyph& g = glyph(nextCodePoint(utf8, i));
        pen += kerning26(previous, g.glyphIndex);
        previous = g.glyphIndex;
        if (g.width > 0 && g.height > 0) {
            ink = ink.united(
                {static_cast<int>((pen + 32) >> 6) + g.left, baseline - g.top, g.width, g.height});
        }
        pen += g.advance26;
    }
    return ink;
}

Rect FontFace::draw(Layer& layer, int x, int baseline, std::string_view utf8, Argb32 color) {
    long pen = static_cast<long>(x) * 64;
    std::uint32_t previous = 0;
    Rect ink;
    for (std::size_t i = 0; i < utf8.size();) {
        const Glyph& g = glyph(nextCodePoint(utf8, i));
        pen += kerning26(previous, g.glyphIndex);
        previous = g.glyphIndex;
        const int left = static_cast<int>((pen + 32) >> 6) + g.left;
        const int top = baseline - g.top;
        if (g.width > 0 && g.height > 0) {
            layer.blendCoverage(left, top, coverage(g), g.width, g.height, g.width, color);
            ink = ink.united({left, top, g.width, g.height});
        }
        pen += g.advance26;
    }
    return ink;
}

Fonts::Fonts(const std::filesystem::path& file) : file_(file) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(file, error)) {
        throw Error::inFile(file,
                            "font file not found (install fonts-dejavu-core for the default "
                            "font, or name another TrueType/OpenType file)");
    }
    FT_Library library = nullptr;
    if (FT_Init_FreeType(&library) != 0) throw Error("FreeType cannot be initialised");
    library_ = library;
    try {
        // Opening one size checks the file is a font before the UI uses it.
        at(16);
    } catch (...) {
        FT_Done_FreeType(library);
        throw;
    }
}

Fonts::~Fonts() {
    faces_.clear();
    if (library_ != nullptr) FT_Done_FreeType(static_cast<FT_Library>(library_));
}

std::size_t Fonts::lateGlyphs() const {
    std::size_t late = 0;
    for (const auto& [size, face] : faces_) late += face->lateGlyphs();
    return late;
}

FontFace& Fonts::at(int pixelSize) {
    auto found = faces_.find(pixelSize);
    if (found != faces_.end()) return *found->second;
    auto face = std::make_unique<FontFace>(library_, file_, pixelSize);
    return *faces_.emplace(pixelSize, std::move(face)).first->second;
}

}  // namespace marq::gfx::ui
