#pragma once
// Private to the tracking room: classic ARToolKit template markers
// (marq/track/template_pattern.h). A quad's interior, sampled on the
// same grid, is compared with every rotation of every pattern by normalized
// correlation, in integers.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "marq/track/template_pattern.h"

namespace marq::track {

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
