#include "marq/base/config_table.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace marq::config {

bool Range::contains(double value) const {
    if (min && (minExclusive ? !(value > *min) : !(value >= *min))) return false;
    if (max && (maxExclusive ? !(value < *max) : !(value <= *max))) return false;
    return true;
}

std::string Range::text() const {
    if (min && max) {
        if (!minExclusive && !maxExclusive) return formatNumber(*min) + ".." + formatNumber(*max);
        return std::string("in ") + (minExclusive ? "(" : "[") + formatNumber(*min) + ", " +
               formatNumber(*max) + (maxExclusive ? ")" : "]");
    }
    if (min) {
        if (*min == 0) return minExclusive ? "positive" : "0 or more";
        return minExclusive ? "above " + formatNumber(*min) : formatNumber(*min) + " or more";
    }
    if (max) return maxExclusive ? "below " + formatNumber(*max) : formatNumber(*max) + " or less";
    return {};
}

std::string formatNumber(double value) {
    // 15 significant digits read back exactly for every bound and default in
    // the tables (all are short decimals); %g drops the trailing zeros.
    char text[32];
    std::snprintf(text, sizeof text, "%.15g", value);
    return text;
}

std::size_t editDistance(std::string_view a, std::string_view b) {
    // Three rows of the dynamic programme: two back for transpositions.
    std::vector<std::size_t> before(b.size() + 1), previous(b.size() + 1), current(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        current[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t substitution = a[i - 1] == b[j - 1] ? 0 : 1;
            current[j] =
                std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + substitution});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                current[j] = std::min(current[j], before[j - 2] + 1);
        }
        std::swap(before, previous);
        std::swap(previous, current);
    }
    return previous[b.size()];
}

std::string closestName(std::string_view wrong, const std::vector<std::string>& candidates) {
    // A third of the letters: "sauce" (5) reaches "source" (2 edits), "ui"
    // reaches nothing but one-letter slips.
    const std::size_t limit = std::max<std::size_t>(1, (wrong.size() + 1) / 3);
    std::string best;
    std::size_t bestDistance = limit + 1;
    for (const std::string& candidate : candidates) {
        const std::size_t d = editDistance(wrong, candidate);
        if (d < bestDistance) {
            bestDistance = d;
            best = candidate;
        }
    }
    return best;
}

void rethrowAt(const Field& field, const Error& error) {
    const std::string prefix = field.reader.file().string() + ":";
    if (std::string_view(error.what()).substr(0, prefix.size()) == prefix) throw error;
    field.fail(error.what());
}

std::string joinNames(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
    return out;
}

}  // namespace marq::config
