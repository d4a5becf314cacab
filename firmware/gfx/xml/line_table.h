#pragma once
/// \file
/// Line numbers for the graphics room's XML readers (scene files, UI
/// files). pugixml reports byte offsets; every message names a line.

#include <algorithm>
#include <cstddef>
#include <string_view>
#include <vector>

namespace marq::gfx::xml {

class LineTable {
public:
    explicit LineTable(std::string_view text) {
        for (std::size_t i = 0; i < text.size(); ++i) {
            if (text[i] == '\n') newlines_.push_back(static_cast<std::ptrdiff_t>(i));
        }
    }
    /// 1-based line of a byte offset.
    int lineAt(std::ptrdiff_t offset) const {
        return 1 + static_cast<int>(std::lower_bound(newlines_.begin(), newlines_.end(), offset) -
                                    newlines_.begin());
    }

private:
    std::vector<std::ptrdiff_t> newlines_;
};

}  // namespace marq::gfx::xml
