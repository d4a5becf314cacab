// Reading classic ARToolKit .patt files (outside the hot path).

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "marq/base/error.h"
#include "template_matcher.h"

namespace marq::track {

TemplatePattern parseTemplatePattern(std::string_view text, const std::string& fileName) {
    constexpr int kRows = 4 * 3 * kTemplateSide;  // rotations x colour planes x rows
    TemplatePattern pattern;
    pattern.name = fileName;
    std::array<std::array<int, kTemplateCells>, 4> sums{};
    int row = 0;
    int lineNumber = 0;
    std::size_t position = 0;
    // A final newline ends the last line; it does not start another, so a
    // truncated file is reported at its last line.
    while (position < text.size()) {
        const std::size_t end = std::min(text.find('\n', position), text.size());
        const std::string_view line = text.substr(position, end - position);
        position = end + 1;
        ++lineNumber;
        if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
        if (row >= kRows) {
            throw Error::atLine(fileName, lineNumber,
                                "unexpected data after the 4 rotations x 3 colour planes x 16 "
                                "rows of a .patt pattern");
        }
        const int rotation = row / (3 * kTemplateSide);
        const int y = row % kTemplateSide;
        int count = 0;
        std::size_t i = 0;
        while (i < line.size()) {
            while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
            if (i >= line.size()) break;
            const std::size_t start = i;
            int value = 0;
            while (i < line.size() && line[i] >= '0' && line[i] <= '9' && value <= 255)
                value = value * 10 + (line[i++] - '0');
            if (i == start ||
                (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ||
                value > 255) {
                throw Error::atLine(fileName, lineNumber,
                                    "expected grey levels 0..255 separated by spaces, got '" +
                                        std::string(line.substr(
                                            start, line.find_first_of(" \t\r", start) - start)) +
                                        "'");
            }
            if (count < kTemplateSide) sums[rotation][y * kTemplateSide + count] += value;
            ++count;
        }
        if (count != kTemplateSide) {
            throw Error::atLine(fileName, lineNumber,
                                "expected 16 grey levels per row, got " + std::to_string(count));
        }
        ++row;
    }
    if (row != kRows) {
        throw Error::atLine(fileName, std::max(lineNumber, 1),
                            "a .patt pattern has 4 rotations x 3 colour planes x 16 rows (192), "
                            "the file ends after " +
                                std::to_string(row));
    }
    for (int r = 0; r < 4; ++r) {
        for (int i = 0; i < kTemplateCells; ++i)
            pattern.rotations[r][i] = static_cast<std::uint8_t>((sums[r][i] + 1) / 3);
    }
    return pattern;
}

TemplatePattern loadTemplatePattern(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error::fromErrno("cannot open template pattern " + path, errno);
    std::ostringstream text;
    text << in.rdbuf();
    return parseTemplatePattern(text.str(), path);
}

}  // namespace marq::track
