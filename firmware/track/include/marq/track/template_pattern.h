#pragma once
/// \file
/// Classic ARToolKit template (.patt) patterns: a 16x16 picture of the area
/// inside the black border (the inner half of the marker) in four rotations,
/// each stored as three colour planes; marq keeps luminance, the mean of the
/// planes. The tracker matches them (TrackerConfig::templateFiles); synth
/// draws them.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace marq::track {

constexpr int kTemplateSide = 16;
constexpr int kTemplateCells = kTemplateSide * kTemplateSide;

/// One pattern: rotation k is the marker turned k quarter turns
/// counter-clockwise (ARToolKit's mk_patt order), rows from the top.
struct TemplatePattern {
    std::string name;  ///< the file it came from
    std::array<std::array<std::uint8_t, kTemplateCells>, 4> rotations{};
};

/// Parses the text of a .patt file: 4 x 3 x 16 lines of 16 integers 0..255
/// (blank lines between blocks are allowed). Throws marq::Error with
/// file:line and what was expected.
TemplatePattern parseTemplatePattern(std::string_view text, const std::string& fileName);
/// Reads and parses a .patt file (marq::Error naming the file on failure).
TemplatePattern loadTemplatePattern(const std::string& path);

}  // namespace marq::track
