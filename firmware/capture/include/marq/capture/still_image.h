#pragma once
/// \file
/// Single greyscale images for `marq track`: binary PGM (P5, 8-bit), PNG
/// (libpng) and JPEG (libjpeg-turbo, in builds with MARQ_WITH_JPEG). The
/// image owns its 8-bit luminance pixels; frame() views them as a one-frame
/// Grey stream. Loading allocates (the whole file, then the pixels): stills
/// are read once per command, not per frame.
///
/// What each format gives (docs/tracker.md, "Still images"):
/// - PGM: maxval below 255 is scaled to 0..255; 16-bit images are rejected.
/// - PNG: every colour type and depth; palette entries are expanded, 16-bit
///   samples scaled to 8, alpha (and tRNS) composited onto white, RGB turned
///   into Y' = 0.299 R + 0.587 G + 0.114 B (BT.601, on the stored values).
/// - JPEG: libjpeg-turbo's greyscale output (JCS_GRAYSCALE): the Y component
///   of YCbCr files as libjpeg's accurate integer IDCT (JDCT_ISLOW) decodes
///   it, the chroma is never converted; RGB files get libjpeg's BT.601 sum.
///   CMYK/YCCK files are rejected. Corrupt-data warnings are errors.
/// All formats: width and height 1..16384.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "marq/capture/frame.h"

namespace marq::capture {

enum class StillFormat { Pgm, Png, Jpeg };

class StillImage {
public:
    /// The still format a file name's extension names (.pgm, .png, .jpg or
    /// .jpeg, any case), or nullopt.
    static std::optional<StillFormat> formatOf(const std::filesystem::path& file);
    /// False in builds without libjpeg-turbo (MARQ_WITH_JPEG=OFF), where
    /// loadJpeg() throws.
    static bool jpegSupported();

    /// Loads `file` in the format its extension names. Throws marq::Error
    /// naming the file for an unknown extension and for what the loaders
    /// below refuse.
    static StillImage load(const std::filesystem::path& file);
    /// Throws marq::Error ("FILE: byte N: expected ...") on malformed input.
    static StillImage loadPgm(const std::filesystem::path& file);
    /// Throws marq::Error ("FILE: byte N: bad PNG: ...") on malformed input.
    static StillImage loadPng(const std::filesystem::path& file);
    /// Throws marq::Error ("FILE: byte N: bad JPEG: ...") on malformed input,
    /// on CMYK files and on files that need more than 512 MB to decode.
    static StillImage loadJpeg(const std::filesystem::path& file);

    /// An image of width x height row-major pixels (stride = width). Throws
    /// marq::Error when the sizes disagree.
    StillImage(int width, int height, std::vector<std::uint8_t> pixels);

    /// A Grey frame (sequence 0, timestamp 0) viewing this image's pixels;
    /// valid while the image lives.
    Frame frame() const;
    int width() const { return width_; }
    int height() const { return height_; }

private:
    StillImage() = default;

    int width_ = 0, height_ = 0;
    std::vector<std::uint8_t> pixels_;
};

}  // namespace marq::capture
