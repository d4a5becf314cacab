#pragma once
/// \file
/// XRGB8888 pixel memory the compositor draws into.

#include <cstdint>
#include <vector>

namespace marq::gfx {

/// 0x00RRGGBB
using Xrgb = std::uint32_t;
constexpr Xrgb rgb(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    return (Xrgb{r} << 16) | (Xrgb{g} << 8) | Xrgb{b};
}

/// Non-owning: a dumb buffer, a mapped scanout buffer or MemoryFramebuffer.
struct FramebufferView {
    Xrgb* pixels = nullptr;
    int width = 0;
    int height = 0;
    int stridePixels = 0;

    Xrgb& at(int x, int y) const { return pixels[y * stridePixels + x]; }
};

class MemoryFramebuffer {
public:
    MemoryFramebuffer(int width, int height)
        : width_(width), height_(height), pixels_(static_cast<std::size_t>(width) * height) {}
    FramebufferView view() { return {pixels_.data(), width_, height_, width_}; }

private:
    int width_, height_;
    std::vector<Xrgb> pixels_;
};

}  // namespace marq::gfx
