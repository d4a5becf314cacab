// Normalized correlation of template markers, in integers: this translation
// unit is in the hot path and must stay free of floating point (tests
// compile it for aarch64 with -mgeneral-regs-only).

#include "template_matcher.h"

#include "fixed_point.h"

namespace marq::track {
namespace {

/// Values centred on their mean, scaled by the cell count so they stay
/// integers: N * v - sum(v). Returns |centred|.
template <typename T>
std::int64_t centre(const T* values, std::int32_t* centred) {
    std::int64_t sum = 0;
    for (int i = 0; i < kTemplateCells; ++i) sum += values[i];
    std::uint64_t squares = 0;
    for (int i = 0; i < kTemplateCells; ++i) {
        centred[i] = static_cast<std::int32_t>(kTemplateCells * values[i] - sum);
        squares += static_cast<std::uint64_t>(static_cast<std::int64_t>(centred[i]) * centred[i]);
    }
    return static_cast<std::int64_t>(fixed::isqrt(squares));
}

}  // namespace

TemplateMatcher::TemplateMatcher(const std::vector<TemplatePattern>& patterns, int minConfidenceQ16)
    : minConfidenceQ16_(minConfidenceQ16) {
    patterns_.resize(patterns.size());
    for (std::size_t p = 0; p < patterns.size(); ++p) {
        for (int r = 0; r < 4; ++r) {
            Prepared& prepared = patterns_[p][static_cast<std::size_t>(r)];
            prepared.norm = centre(patterns[p].rotations[static_cast<std::size_t>(r)].data(),
                                   prepared.centred.data());
        }
    }
}

TemplateMatcher::Match TemplateMatcher::match(const std::int32_t* sample) const {
    Match best;
    std::int32_t centred[kTemplateCells];
    const std::int64_t sampleNorm = centre(sample, centred);
    // A flat interior (less than about one grey level of spread) matches
    // nothing: its correlation is undefined.
    if (sampleNorm < std::int64_t{kTemplateCells} * 16) return best;
    for (std::size_t p = 0; p < patterns_.size(); ++p) {
        for (int r = 0; r < 4; ++r) {
            const Prepared& prepared = patterns_[p][static_cast<std::size_t>(r)];
            if (prepared.norm == 0) continue;
            std::int64_t dot = 0;
            for (int i = 0; i < kTemplateCells; ++i)
                dot += static_cast<std::int64_t>(centred[i]) * prepared.centred[i];
            // |dot| <= 2^40 here and the norms are below 2^21 each, so the
            // Q16 quotient fits.
            const std::int64_t confidence =
                (dot >> 8) * 65536 / ((sampleNorm * prepared.norm) >> 8 | 1);
            if (confidence > best.confidenceQ16) {
                best.confidenceQ16 = static_cast<int>(confidence);
                best.pattern = static_cast<int>(p);
                best.rotation = r;
            }
        }
    }
    if (best.confidenceQ16 < minConfidenceQ16_) best.pattern = -1;
    return best;
}

}  // namespace marq::track
