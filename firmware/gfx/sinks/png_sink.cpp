#include "png_sink.h"

#include <png.h>

#include <cerrno>
#include <cinttypes>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

#include "marq/base/error.h"

namespace marq::gfx {
namespace {

// Speed over size: these are debug/regression outputs written at frame rate.
constexpr int kCompressionLevel = 2;

struct PngErrorContext {
    char message[256];
};

[[noreturn]] void onPngError(png_structp png, png_const_charp message) {
    auto* context = static_cast<PngErrorContext*>(png_get_error_ptr(png));
    std::snprintf(context->message, sizeof context->message, "%s", message);
    png_longjmp(png, 1);
}

void onPngWarning(png_structp, png_const_charp) {
    // Warnings concern optional chunks we never write; stay quiet.
}

// libpng reports errors by longjmp, which must not cross C++ frames with
// destructors, so this function holds only trivially destructible state and
// reports failure through its return value. Returns nullptr on success.
const char* writePng(std::FILE* file, const FramebufferView& picture, std::uint8_t* row,
                     PngErrorContext* context) {
    png_structp png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, context, onPngError, onPngWarning);
    if (png == nullptr) return "cannot create libpng writer";
    png_infop info = png_create_info_struct(png);
    if (info == nullptr) {
        png_destroy_write_struct(&png, nullptr);
        return "cannot create libpng info";
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return context->message;
    }
    png_init_io(png, file);
    png_set_compression_level(png, kCompressionLevel);
    png_set_IHDR(png, info, static_cast<png_uint_32>(picture.width),
                 static_cast<png_uint_32>(picture.height), 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < picture.height; ++y) {
        const Xrgb* src = &picture.at(0, y);
        for (int x = 0; x < picture.width; ++x) {
            row[3 * x + 0] = static_cast<std::uint8_t>(src[x] >> 16);
            row[3 * x + 1] = static_cast<std::uint8_t>(src[x] >> 8);
            row[3 * x + 2] = static_cast<std::uint8_t>(src[x]);
        }
        png_write_row(png, row);
    }
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return nullptr;
}

// Writes `picture` to tmpPath, then renames it to path. `row` holds
// 3 * picture.width bytes.
void writePngFile(const char* path, const char* tmpPath, const FramebufferView& picture,
                  std::uint8_t* row) {
    std::FILE* file = std::fopen(tmpPath, "wb");
    if (file == nullptr) {
        const int openErrno = errno;
        throw Error::fromErrno(std::string("cannot create ") + tmpPath, openErrno);
    }
    PngErrorContext context{};
    const char* failure = writePng(file, picture, row, &context);
    bool flushed = std::fflush(file) == 0 && std::ferror(file) == 0;
    int flushErrno = errno;
    if (std::fclose(file) != 0 && flushed) {
        flushed = false;
        flushErrno = errno;
    }
    if (failure != nullptr || !flushed) {
        std::remove(tmpPath);
        if (failure != nullptr) {
            throw Error(std::string(tmpPath) + ": PNG write failed: " + failure);
        }
        throw Error::fromErrno(std::string("cannot write ") + tmpPath, flushErrno);
    }
    if (std::rename(tmpPath, path) != 0) {
        const int renameErrno = errno;
        std::remove(tmpPath);
        throw Error::fromErrno(std::string("cannot rename to ") + path, renameErrno);
    }
}

}  // namespace

void writePng(const std::filesystem::path& file, const FramebufferView& picture) {
    std::vector<std::uint8_t> row(static_cast<std::size_t>(picture.width) * 3);
    const std::string tmpPath = file.string() + ".tmp";
    writePngFile(file.c_str(), tmpPath.c_str(), picture, row.data());
}

PngSink::PngSink(const std::filesystem::path& directory, int width, int height)
    : directory_(directory),
      width_(width),
      height_(height),
      row_(static_cast<std::size_t>(width) * 3),
      path_(directory.native().size() + 64),
      tmpPath_(path_.size()) {}

void PngSink::formatPaths() {
    const char* dir = directory_.c_str();
    std::snprintf(path_.data(), path_.size(), "%s/frame_%06" PRIu64 ".png", dir, frames_);
    std::snprintf(tmpPath_.data(), tmpPath_.size(), "%s/frame_%06" PRIu64 ".png.tmp", dir, frames_);
}

void PngSink::write(const FramebufferView& picture) {
    if (closed_) throw Error("png sink " + directory_.string() + ": write after close");
    if (picture.width != width_ || picture.height != height_) {
        throw Error("png sink " + directory_.string() + ": picture is " +
                    std::to_string(picture.width) + "x" + std::to_string(picture.height) +
                    ", expected " + std::to_string(width_) + "x" + std::to_string(height_));
    }
    formatPaths();
    // Written under a temporary name and renamed, so that a reader watching
    // the directory never sees a half-written frame.
    writePngFile(path_.data(), tmpPath_.data(), picture, row_.data());
    ++frames_;
}

void PngSink::close() { closed_ = true; }

}  // namespace marq::gfx
