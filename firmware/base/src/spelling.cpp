#include "marq/base/spelling.h"

#include <algorithm>
#include <vector>

namespace marq {

std::size_t editDistance(std::string_view a, std::string_view b) {
    // Three rows of the Damerau (optimal string alignment) table: the swap
    // looks two rows back.
    std::vector<std::size_t> twoBack(b.size() + 1), previous(b.size() + 1), current(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        current[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t substitution = a[i - 1] == b[j - 1] ? 0 : 1;
            current[j] =
                std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + substitution});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                current[j] = std::min(current[j], twoBack[j - 2] + 1);
        }
        std::swap(twoBack, previous);
        std::swap(previous, current);
    }
    return previous[b.size()];
}

std::optional<std::string> closestSpelling(std::string_view word,
                                           std::span<const std::string> candidates) {
    constexpr std::size_t kMaxEdits = 2;
    std::optional<std::string> best;
    std::size_t bestDistance = kMaxEdits + 1;
    for (const std::string& candidate : candidates) {
        const std::size_t d = editDistance(word, candidate);
        if (d < bestDistance && 2 * d < word.size()) {
            best = candidate;
            bestDistance = d;
        }
    }
    return best;
}

}  // namespace marq
