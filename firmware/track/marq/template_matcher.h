#pragma once
// Private to the tracking room: classic ARToolKit template markers. A .patt
// file holds a 16x16 picture of the area inside the black border (the inner
// half of the marker) in four rotations, each as three colour planes; marq
// reads luminance, the mean of the planes. A quad's interior, sampled on the
// same grid, is compared with every rotation of every pattern by normalized
// correlation, in integers.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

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

class TemplateMatcher {
public:
    struct Match {
        int pattern = -1;
        int rotation = 0;       ///< rotation block of the pattern that matched
        int confidenceQ16 = 0;  ///< normalized correlation, 65536 = identical
    };

    TemplateMatcher() = default;
    TemplateMatcher(const std::vector<TemplatePattern>& patterns, int minConfidenceQ16);

    bool empty() const { return patterns_.empty(); }
    int minConfidenceQ16() const { return minConfidenceQ16_; }

    /// Best pattern and rotation for a 16x16 grey sample (row-major, rows from
    /// the quad's first corner towards its fourth); pattern -1 when nothing
    /// reaches the minimum confidence or the sample is flat.
    Match match(const std::int32_t* sample) const;

private:
    struct Prepared {
        std::array<std::int32_t, kTemplateCells> centred;  ///< N * p - sum(p)
        std::int64_t norm = 0;                             ///< |centred|
    };
    std::vector<std::array<Prepared, 4>> patterns_;
    int minConfidenceQ16_ = 0;
};

}  // namespace marq::track
