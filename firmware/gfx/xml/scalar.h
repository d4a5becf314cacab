#pragma once
/// \file
/// The number syntax of the graphics room's XML files (scene fields, UI
/// attributes): std::from_chars over the whole text, in the C locale.

#include <charconv>
#include <optional>
#include <string_view>
#include <system_error>

namespace marq::gfx::xml {

/// The whole of `text` as a T (int, float, double); nullopt when it is
/// empty, not a number or has anything after the number. No leading '+'
/// (std::from_chars takes none).
template <typename T>
std::optional<T> parseScalar(std::string_view text) {
    T value{};
    const char* last = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), last, value);
    if (text.empty() || ec != std::errc() || ptr != last) return std::nullopt;
    return value;
}

}  // namespace marq::gfx::xml
