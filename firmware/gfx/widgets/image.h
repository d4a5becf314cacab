#pragma once
/// \file
/// PNG images for the widget layer, premultiplied once at load.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace marq::gfx::ui {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint32_t> pixels;  ///< premultiplied 0xAARRGGBB, row-major
};

/// Any PNG libpng reads (grey, palette, RGB, with or without alpha).
/// Throws marq::Error naming the file and libpng's reason.
Image loadPng(const std::filesystem::path& file);

}  // namespace marq::gfx::ui
