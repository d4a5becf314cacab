#include "marq/synth/frame_stamp.h"

#include <algorithm>

namespace marq::synth {
namespace {

constexpr std::uint8_t kWhite = 235;
constexpr std::uint8_t kBlack = 16;

// Block b occupies columns [b*size, (b+1)*size) of rows [size/2, size/2+size):
// half a block of white guard above, the code, then half a block below.
int codeTop(int size) { return size / 2; }

}  // namespace

int stampBlockSize(int width) { return std::max(4, width / 80); }

void drawFrameStamp(std::uint8_t* luma, int width, int height, int stride,
                    std::uint32_t frameNumber) {
    const int size = stampBlockSize(width);
    const int rows = std::min(height, 2 * size);
    const int columns = std::min(width, kStampBlocks * size + size / 2);
    for (int y = 0; y < rows; ++y) std::fill_n(luma + y * stride, columns, kWhite);
    for (int block = 0; block < kStampBlocks; ++block) {
        bool white;
        if (block == 0) {
            white = true;
        } else if (block == kStampBlocks - 1) {
            white = false;
        } else {
            white = (frameNumber >> (kStampBits - block)) & 1U;
        }
        for (int y = codeTop(size); y < std::min(rows, codeTop(size) + size); ++y) {
            const int x0 = block * size;
            if (x0 >= width) break;
            std::fill_n(luma + y * stride + x0, std::min(size, width - x0),
                        white ? kWhite : kBlack);
        }
    }
}

std::optional<std::uint32_t> readFrameStamp(const std::uint8_t* luma, int width, int height,
                                            int stride, int pixelStep) {
    const int size = stampBlockSize(width);
    if (height < 2 * size || width < kStampBlocks * size) return std::nullopt;
    // Average the central half of each block: robust to blur at block edges.
    auto blockMean = [&](int x0, int y0) {
        int sum = 0, count = 0;
        for (int y = y0 + size / 4; y < y0 + size - size / 4; ++y) {
            for (int x = x0 + size / 4; x < x0 + size - size / 4; ++x) {
                sum += luma[y * stride + x * pixelStep];
                ++count;
            }
        }
        return count ? sum / count : 0;
    };
    const int top = codeTop(size);
    const int start = blockMean(0, top);
    const int stop = blockMean((kStampBlocks - 1) * size, top);
    if (start - stop < 80) return std::nullopt;
    const int threshold = (start + stop) / 2;
    std::uint32_t value = 0;
    for (int bit = 0; bit < kStampBits; ++bit) {
        value = (value << 1) | (blockMean((bit + 1) * size, top) > threshold ? 1U : 0U);
    }
    return value;
}

}  // namespace marq::synth
