#include "scene/gltf_images.h"

#include <png.h>

#include <array>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

#include "marq/base/error.h"

namespace marq::gfx::scene {
namespace {

constexpr std::array<std::uint8_t, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
// Signature, then IHDR: length (4), type (4), width, height (4 each), bit
// depth, colour type, compression, filter, interlace (1 each), CRC (4).
constexpr std::size_t kPngIhdrEnd = 8 + 8 + 13;

[[noreturn]] void refuse(const std::string& what) { throw Error(what); }

std::uint32_t bigEndian32(const std::uint8_t* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           std::uint32_t{p[3]};
}

int bigEndian16(const std::uint8_t* p) { return (p[0] << 8) | p[1]; }

std::string hexBytes(std::span<const std::uint8_t> bytes, std::size_t count) {
    std::string out;
    char byte[4];
    for (std::size_t i = 0; i < count && i < bytes.size(); ++i) {
        std::snprintf(byte, sizeof byte, i == 0 ? "%02x" : " %02x", bytes[i]);
        out += byte;
    }
    return out.empty() ? "no bytes" : out;
}

void checkSize(const char* format, std::uint64_t width, std::uint64_t height) {
    if (width == 0 || height == 0 || width > kMaxImageSide || height > kMaxImageSide) {
        refuse(std::string("the ") + format + " header says " + std::to_string(width) + " x " +
               std::to_string(height) + " pixels; textures may be 1.." +
               std::to_string(kMaxImageSide) + " pixels a side");
    }
}

ImageHeader pngHeader(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < kPngIhdrEnd) {
        refuse("the PNG ends at byte " + std::to_string(bytes.size()) +
               ", inside its header (IHDR ends at byte " + std::to_string(kPngIhdrEnd) + ")");
    }
    const std::uint8_t* ihdr = bytes.data() + 8;
    if (bigEndian32(ihdr) != 13 || std::memcmp(ihdr + 4, "IHDR", 4) != 0) {
        refuse("the PNG's first chunk is not a 13-byte IHDR (length " +
               std::to_string(bigEndian32(ihdr)) + ", type " + hexBytes(bytes.subspan(12), 4) +
               ")");
    }
    ImageHeader header;
    header.format = ImageFormat::Png;
    const std::uint32_t width = bigEndian32(ihdr + 8);
    const std::uint32_t height = bigEndian32(ihdr + 12);
    checkSize("PNG", width, height);
    header.width = static_cast<int>(width);
    header.height = static_cast<int>(height);
    header.bitsPerChannel = ihdr[16];
    if (header.bitsPerChannel == 16) {
        refuse("the PNG has 16 bits per channel; textures take 8 (export it with 8-bit channels)");
    }
    return header;
}

/// SOF0..SOF15 are frame headers, except C4 (DHT), C8 (JPG) and CC (DAC).
bool isFrameHeader(std::uint8_t marker) {
    return marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
}

/// Markers without a length: RST0..7, TEM.
bool isStandalone(std::uint8_t marker) {
    return (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01;
}

ImageHeader jpegHeader(std::span<const std::uint8_t> bytes) {
    std::size_t at = 2;  // after SOI
    for (;;) {
        if (at >= bytes.size()) {
            refuse("the JPEG ends at byte " + std::to_string(bytes.size()) +
                   " before its frame header (SOF)");
        }
        if (bytes[at] != 0xFF) {
            refuse("the JPEG has byte " + hexBytes(bytes.subspan(at), 1) + " at " +
                   std::to_string(at) + " where a marker (ff xx) belongs");
        }
        while (at < bytes.size() && bytes[at] == 0xFF) ++at;  // fill bytes
        if (at >= bytes.size()) continue;
        const std::uint8_t marker = bytes[at++];
        if (isStandalone(marker)) continue;
        if (marker == 0xD9 || marker == 0xDA) {
            refuse("the JPEG has no frame header (SOF) before its " +
                   std::string(marker == 0xDA ? "scan (SOS)" : "end (EOI)"));
        }
        if (at + 2 > bytes.size()) {
            refuse("the JPEG ends at byte " + std::to_string(bytes.size()) +
                   " inside a segment's length");
        }
        const auto length = static_cast<std::size_t>(bigEndian16(&bytes[at]));
        if (length < 2 || at + length > bytes.size()) {
            refuse("the JPEG's segment at byte " + std::to_string(at - 2) + " says " +
                   std::to_string(length) + " bytes; the file has " +
                   std::to_string(bytes.size() - at) + " left");
        }
        if (isFrameHeader(marker)) {
            // Length, precision, height, width, component count.
            if (length < 8) {
                refuse("the JPEG's frame header has " + std::to_string(length) +
                       " bytes, at least 8 expected");
            }
            ImageHeader header;
            header.format = ImageFormat::Jpeg;
            header.bitsPerChannel = bytes[at + 2];
            const int height = bigEndian16(&bytes[at + 3]);
            const int width = bigEndian16(&bytes[at + 5]);
            checkSize("JPEG", static_cast<std::uint64_t>(width),
                      static_cast<std::uint64_t>(height));
            if (header.bitsPerChannel != 8) {
                refuse("the JPEG has " + std::to_string(header.bitsPerChannel) +
                       "-bit samples; textures take 8");
            }
            header.width = width;
            header.height = height;
            return header;
        }
        at += length;
    }
}

// ---- libpng ---------------------------------------------------------------

struct PngInput {
    const std::uint8_t* data;
    std::size_t size;
    std::size_t offset;
};

struct PngMessage {
    char text[256];
};

[[noreturn]] void onPngError(png_structp png, png_const_charp message) {
    auto* out = static_cast<PngMessage*>(png_get_error_ptr(png));
    std::snprintf(out->text, sizeof out->text, "%s", message);
    png_longjmp(png, 1);
}

// Warnings concern ancillary chunks (an sRGB profile libpng knows to be
// wrong, text encodings) that a texture does not use; stb_image ignored them.
void onPngWarning(png_structp, png_const_charp) {}

void readPngBytes(png_structp png, png_bytep out, png_size_t count) {
    auto* in = static_cast<PngInput*>(png_get_io_ptr(png));
    if (count > in->size - in->offset) {
        auto* message = static_cast<PngMessage*>(png_get_error_ptr(png));
        std::snprintf(message->text, sizeof message->text,
                      "the PNG ends at byte %zu, inside a chunk that needs %zu more", in->size,
                      count - (in->size - in->offset));
        png_longjmp(png, 1);
    }
    std::memcpy(out, in->data + in->offset, count);
    in->offset += count;
}

// libpng reports errors by longjmp, which must not cross C++ frames with
// destructors, so this function holds only trivially destructible state
// (the caller owns the pixels and the row pointers) and reports failure
// through its return value: nullptr on success, else the message.
const char* decodePngRows(PngInput* in, png_bytep* rows, int width, PngMessage* message) {
    png_structp png =
        png_create_read_struct(PNG_LIBPNG_VER_STRING, message, onPngError, onPngWarning);
    if (png == nullptr) return "cannot create a libpng reader";
    png_infop info = png_create_info_struct(png);
    if (info == nullptr) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        return "cannot create libpng's image information";
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        return message->text;
    }
    png_set_read_fn(png, in, readPngBytes);
    // The header was checked already; libpng checks again what it parses.
    png_set_user_limits(png, kMaxImageSide, kMaxImageSide);
    png_read_info(png, info);
    // stb_image's RGBA: palette to RGB, grey below 8 bits scaled, tRNS to
    // alpha; grey to RGB; opaque alpha where there is none.
    png_set_expand(png);
    png_set_gray_to_rgb(png);
    png_set_add_alpha(png, 0xFF, PNG_FILLER_AFTER);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_rowbytes(png, info) != static_cast<png_size_t>(width) * 4) {
        png_error(png, "the PNG does not decode to 8-bit RGBA rows");
    }
    png_read_image(png, rows);
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    return nullptr;
}

}  // namespace

ImageHeader readImageHeader(std::span<const std::uint8_t> bytes) {
    if (bytes.size() >= kPngSignature.size() &&
        std::memcmp(bytes.data(), kPngSignature.data(), kPngSignature.size()) == 0) {
        return pngHeader(bytes);
    }
    if (bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8) return jpegHeader(bytes);
    refuse("neither a PNG nor a JPEG (the first bytes are " + hexBytes(bytes, 8) +
           "): glTF 2.0 images are image/png or image/jpeg");
}

RgbaImage decodePng(std::span<const std::uint8_t> bytes, const ImageHeader& header) {
    RgbaImage image;
    image.width = header.width;
    image.height = header.height;
    const auto rowBytes = static_cast<std::size_t>(header.width) * 4;
    image.rgba.resize(rowBytes * static_cast<std::size_t>(header.height));
    std::vector<png_bytep> rows(static_cast<std::size_t>(header.height));
    for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = image.rgba.data() + y * rowBytes;
    PngInput in{bytes.data(), bytes.size(), 0};
    PngMessage message{};
    if (const char* failed = decodePngRows(&in, rows.data(), header.width, &message)) {
        refuse("cannot decode the PNG: " + std::string(failed));
    }
    return image;
}

}  // namespace marq::gfx::scene
