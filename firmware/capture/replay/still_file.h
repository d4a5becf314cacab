#pragma once
/// \file
/// Private helpers shared by the still-image loaders (still_image.cpp,
/// still_png.cpp, still_jpeg.cpp).

#include <cstdint>
#include <filesystem>
#include <vector>

namespace marq::capture::detail {

/// Largest width and height of a still, as Y4mSource accepts: a
/// 16384 x 16384 image is 268 MB of luminance.
constexpr int kMaxStillDimension = 16384;

/// The whole of `file` (a regular file). Throws marq::Error naming the file.
std::vector<std::uint8_t> readWholeFile(const std::filesystem::path& file);

}  // namespace marq::capture::detail
