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
