#include "paint/font.h"

#include <array>
#include <cstdint>

namespace marq::gfx::font {
namespace {

// Rows are written as pictures ('#' set, '.' clear) so the table can be
// proofread; they are packed to bits at compile time (bit 4 = left column).
consteval std::uint8_t row(const char (&pattern)[kGlyphWidth + 1]) {
    std::uint8_t bits = 0;
    for (int i = 0; i < kGlyphWidth; ++i) {
        bits = static_cast<std::uint8_t>(bits << 1);
        if (pattern[i] == '#') {
            bits |= 1;
        } else if (pattern[i] != '.') {
            throw "glyph rows may only contain '#' and '.'";
        }
    }
    return bits;
}

struct Glyph {
    char ch;
    std::array<std::uint8_t, kGlyphHeight> rows;
};

using Row = char[kGlyphWidth + 1];
consteval Glyph glyph(char c, const Row& r0, const Row& r1, const Row& r2, const Row& r3,
                      const Row& r4, const Row& r5, const Row& r6) {
    return {c, {row(r0), row(r1), row(r2), row(r3), row(r4), row(r5), row(r6)}};
}

// clang-format off
constexpr std::array kGlyphs = {
    glyph('?', ".###.", "#...#", "....#", "...#.", "..#..", ".....", "..#.."),
    glyph(' ', ".....", ".....", ".....", ".....", ".....", ".....", "....."),
    glyph('#', ".#.#.", ".#.#.", "#####", ".#.#.", "#####", ".#.#.", ".#.#."),
    glyph(':', ".....", ".##..", ".##..", ".....", ".##..", ".##..", "....."),
    glyph('.', ".....", ".....", ".....", ".....", ".....", ".##..", ".##.."),
    glyph(',', ".....", ".....", ".....", ".....", ".##..", "..#..", ".#..."),
    glyph('-', ".....", ".....", ".....", "#####", ".....", ".....", "....."),
    glyph('+', ".....", "..#..", "..#..", "#####", "..#..", "..#..", "....."),
    glyph('=', ".....", ".....", "#####", ".....", "#####", ".....", "....."),
    glyph('_', ".....", ".....", ".....", ".....", ".....", ".....", "#####"),
    glyph('/', ".....", "....#", "...#.", "..#..", ".#...", "#....", "....."),
    glyph('(', "...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#."),
    glyph(')', ".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#..."),
    glyph('0', ".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."),
    glyph('1', "..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."),
    glyph('2', ".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"),
    glyph('3', "#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."),
    glyph('4', "...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."),
    glyph('5', "#####", "#....", "####.", "....#", "....#", "#...#", ".###."),
    glyph('6', "..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."),
    glyph('7', "#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."),
    glyph('8', ".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."),
    glyph('9', ".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."),
    glyph('A', ".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"),
    glyph('B', "####.", "#...#", "#...#", "####.", "#...#", "#...#", "####."),
    glyph('C', ".###.", "#...#", "#....", "#....", "#....", "#...#", ".###."),
    glyph('D', "###..", "#..#.", "#...#", "#...#", "#...#", "#..#.", "###.."),
    glyph('E', "#####", "#....", "#....", "####.", "#....", "#....", "#####"),
    glyph('F', "#####", "#....", "#....", "####.", "#....", "#....", "#...."),
    glyph('G', ".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####"),
    glyph('H', "#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"),
    glyph('I', ".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."),
    glyph('J', "..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."),
    glyph('K', "#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#"),
    glyph('L', "#....", "#....", "#....", "#....", "#....", "#....", "#####"),
    glyph('M', "#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#"),
    glyph('N', "#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"),
    glyph('O', ".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."),
    glyph('P', "####.", "#...#", "#...#", "####.", "#....", "#....", "#...."),
    glyph('Q', ".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#"),
    glyph('R', "####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#"),
    glyph('S', ".####", "#....", "#....", ".###.", "....#", "....#", "####."),
    glyph('T', "#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."),
    glyph('U', "#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."),
    glyph('V', "#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#.."),
    glyph('W', "#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#."),
    glyph('X', "#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"),
    glyph('Y', "#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."),
    glyph('Z', "#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"),
    glyph('a', ".....", ".....", ".###.", "....#", ".####", "#...#", ".####"),
    glyph('b', "#....", "#....", "#.##.", "##..#", "#...#", "#...#", "####."),
    glyph('c', ".....", ".....", ".###.", "#....", "#....", "#...#", ".###."),
    glyph('d', "....#", "....#", ".##.#", "#..##", "#...#", "#...#", ".####"),
    glyph('e', ".....", ".....", ".###.", "#...#", "#####", "#....", ".###."),
    glyph('f', "..##.", ".#..#", ".#...", "###..", ".#...", ".#...", ".#..."),
    glyph('g', ".....", ".####", "#...#", "#...#", ".####", "....#", ".###."),
    glyph('h', "#....", "#....", "#.##.", "##..#", "#...#", "#...#", "#...#"),
    glyph('i', "..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###."),
    glyph('j', "...#.", ".....", "..##.", "...#.", "...#.", "#..#.", ".##.."),
    glyph('k', "#....", "#....", "#..#.", "#.#..", "##...", "#.#..", "#..#."),
    glyph('l', ".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."),
    glyph('m', ".....", ".....", "##.#.", "#.#.#", "#.#.#", "#...#", "#...#"),
    glyph('n', ".....", ".....", "#.##.", "##..#", "#...#", "#...#", "#...#"),
    glyph('o', ".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###."),
    glyph('p', ".....", ".....", "####.", "#...#", "####.", "#....", "#...."),
    glyph('q', ".....", ".....", ".##.#", "#..##", ".####", "....#", "....#"),
    glyph('r', ".....", ".....", "#.##.", "##..#", "#....", "#....", "#...."),
    glyph('s', ".....", ".....", ".###.", "#....", ".###.", "....#", "####."),
    glyph('t', ".#...", ".#...", "###..", ".#...", ".#...", ".#..#", "..##."),
    glyph('u', ".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#"),
    glyph('v', ".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#.."),
    glyph('w', ".....", ".....", "#...#", "#...#", "#.#.#", "#.#.#", ".#.#."),
    glyph('x', ".....", ".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#"),
    glyph('y', ".....", ".....", "#...#", "#...#", ".####", "....#", ".###."),
    glyph('z', ".....", ".....", "#####", "...#.", "..#..", ".#...", "#####"),
};
// clang-format on

// ASCII -> index into kGlyphs; 0 ('?') for characters without a glyph, so a
// lookup is one array access.
constexpr std::array<std::uint8_t, 128> kIndex = [] {
    std::array<std::uint8_t, 128> index{};
    for (std::size_t i = 0; i < kGlyphs.size(); ++i) {
        index[static_cast<unsigned char>(kGlyphs[i].ch)] = static_cast<std::uint8_t>(i);
    }
    return index;
}();
static_assert(kGlyphs.size() < 256);
static_assert(kGlyphs[0].ch == '?', "the fallback glyph must come first");

const Glyph& glyphFor(char c) {
    const auto u = static_cast<unsigned char>(c);
    return kGlyphs[u < kIndex.size() ? kIndex[u] : 0];
}

}  // namespace

bool hasGlyph(char c) {
    const auto u = static_cast<unsigned char>(c);
    return c == '?' || (u < kIndex.size() && kIndex[u] != 0);
}

bool glyphPixel(char c, int column, int row) {
    if (column < 0 || column >= kGlyphWidth || row < 0 || row >= kGlyphHeight) return false;
    return ((glyphFor(c).rows[static_cast<std::size_t>(row)] >> (kGlyphWidth - 1 - column)) & 1) !=
           0;
}

int textWidth(std::string_view text, int scale) {
    if (text.empty() || scale <= 0) return 0;
    return (static_cast<int>(text.size()) * kAdvance - 1) * scale;
}

void drawText(const FramebufferView& fb, int x, int y, std::string_view text, Xrgb color,
              int scale) {
    FramebufferCanvas canvas(fb);
    drawText(canvas, x, y, text, color, scale);
}

void drawText(Canvas& canvas, int x, int y, std::string_view text, Xrgb color, int scale) {
    if (scale <= 0) return;
    // 64-bit positions: a label far outside the picture must not overflow.
    const std::int64_t cell = std::int64_t{kAdvance} * scale;
    const std::int64_t top = y;
    if (top >= canvas.height() || top + std::int64_t{kGlyphHeight} * scale <= 0) return;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const std::int64_t left = x + static_cast<std::int64_t>(i) * cell;
        if (left >= canvas.width()) break;
        if (left + cell <= 0) continue;
        const Glyph& glyph = glyphFor(text[i]);
        for (int r = 0; r < kGlyphHeight; ++r) {
            for (int c = 0; c < kGlyphWidth; ++c) {
                if (((glyph.rows[static_cast<std::size_t>(r)] >> (kGlyphWidth - 1 - c)) & 1) == 0) {
                    continue;
                }
                canvas.fillRect(static_cast<int>(left + c * scale),
                                static_cast<int>(top + r * scale), scale, scale, color);
            }
        }
    }
}

}  // namespace marq::gfx::font
