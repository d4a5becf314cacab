#pragma once
/// \file
/// The images of glTF files, as marq reads them instead of tinygltf's
/// default loader (stb_image). glTF 2.0 images are PNG or JPEG (the spec's
/// image/png and image/jpeg). The size comes from the file's header (PNG
/// IHDR, JPEG SOFn) and is checked against kMaxImageSide before a byte is
/// allocated for pixels: what a header or a chunk length claims costs
/// nothing. stb_image trusted a PNG's IDAT length and asked for 1.6 GB for a
/// 4 x 4 image (tests/data/fuzz/gltf_json-png-idat-length-1.6-gb.gltf).
///
/// Pure functions over bytes the caller owns; they allocate only the decoded
/// image; any thread. Errors are marq::Error with what the bytes say and
/// what was expected; the caller adds the file and the image's index.

#include <cstdint>
#include <span>
#include <vector>

namespace marq::gfx::scene {

/// The largest image side a glTF texture may have, in pixels. A 4096 x 4096
/// texture is 64 MiB as marq's 32-bit texels, and as much again in
/// tinygltf's RGBA copy while loading; 4096 is also GL_MAX_TEXTURE_SIZE on
/// common GLES2 GPUs of embedded boards (the `egl` backend uploads textures
/// whole).
inline constexpr int kMaxImageSide = 4096;

enum class ImageFormat { Png, Jpeg };

/// What an image's header says, before decoding.
struct ImageHeader {
    ImageFormat format = ImageFormat::Png;
    int width = 0;
    int height = 0;
    int bitsPerChannel = 8;
};

/// An image decoded to 8-bit RGBA, rows top first, `width * 4` bytes a row.
struct RgbaImage {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;
};

/// The format and size from the first bytes: the PNG signature and its first
/// chunk (IHDR), or the JPEG markers up to the first frame header (SOF0..15
/// but DHT, JPG and DAC). Throws marq::Error for other formats, a truncated
/// or malformed header, a side of 0 or above kMaxImageSide, and channels
/// other than 8 bits (what marq's textures hold).
ImageHeader readImageHeader(std::span<const std::uint8_t> bytes);

/// Decodes a PNG whose header readImageHeader accepted, through libpng, to
/// RGBA as stb_image did for tinygltf: palettes and grey expanded, tRNS as
/// alpha, 1/2/4-bit grey scaled to 0..255, opaque alpha added, Adam7
/// deinterlaced; no gamma correction (gAMA, sRGB, iCCP are ignored). Throws
/// marq::Error with libpng's message for corrupt data (bad CRC or zlib
/// stream, data that ends early).
RgbaImage decodePng(std::span<const std::uint8_t> bytes, const ImageHeader& header);

}  // namespace marq::gfx::scene
