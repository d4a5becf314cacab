// JPEG stills through libjpeg-turbo, decoded straight to 8-bit luminance
// (JCS_GRAYSCALE: the Y component, no RGB conversion; still_image.h).

// jpeglib.h needs size_t and FILE declared before it.
#include <cstddef>
#include <cstdio>
// clang-format off
#include <jpeglib.h>
#include <jerror.h>
// clang-format on

#include <csetjmp>
#include <string>

#include "marq/base/error.h"
#include "marq/capture/still_image.h"
#include "replay/still_file.h"

namespace marq::capture {
namespace {

// libjpeg's own memory (progressive files keep every coefficient: 2 bytes
// per sample, 805 MB for a 16384 x 16384 4:2:0 picture) stays below this;
// a larger file is refused before libjpeg allocates it. A 48-megapixel
// progressive photo needs 144 MB.
constexpr long kMaxDecoderMemory = 512L << 20;
// A progressive file may have any number of scans, each a pass over the
// whole picture; the limit is TurboJPEG's (TJPARAM_SCANLIMIT), where real
// encoders write about 10.
constexpr int kMaxScans = 500;

// The error manager libjpeg calls into, with the jump back to the step
// running and the message of what failed. Trivially destructible, as
// everything must be that the longjmp crosses.
struct JpegErrors {
    jpeg_error_mgr base;  // first: libjpeg sees only this part
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX + 64];
};

[[noreturn]] void failWith(j_common_ptr cinfo) {
    auto* errors = reinterpret_cast<JpegErrors*>(cinfo->err);
    std::longjmp(errors->jump, 1);
}

[[noreturn]] void onJpegError(j_common_ptr cinfo) {
    auto* errors = reinterpret_cast<JpegErrors*>(cinfo->err);
    char text[JMSG_LENGTH_MAX];
    (*cinfo->err->format_message)(cinfo, text);
    const int code = cinfo->err->msg_code;
    if (code == JERR_NO_BACKING_STORE || code == JERR_OUT_OF_MEMORY) {
        std::snprintf(errors->message, sizeof errors->message,
                      "needs more than %ld MB to decode (libjpeg: %s)", kMaxDecoderMemory >> 20,
                      text);
    } else {
        std::snprintf(errors->message, sizeof errors->message, "%s", text);
    }
    failWith(cinfo);
}

// Level -1 is a corrupt-data warning (a truncated file, a bad Huffman
// code): libjpeg would go on with grey or garbage pixels, which would give
// wrong detections, so it fails like an error. Higher levels are traces.
void onJpegMessage(j_common_ptr cinfo, int level) {
    if (level < 0) onJpegError(cinfo);
}

void onJpegProgress(j_common_ptr cinfo) {
    const auto* decompress = reinterpret_cast<j_decompress_ptr>(cinfo);
    if (decompress->input_scan_number > kMaxScans) {
        auto* errors = reinterpret_cast<JpegErrors*>(cinfo->err);
        std::snprintf(errors->message, sizeof errors->message,
                      "more than %d scans (a progressive file of that many is not a photo)",
                      kMaxScans);
        failWith(cinfo);
    }
}

/// libjpeg's decompressor, destroyed with the loader (also after an error).
class JpegDecoder {
public:
    explicit JpegDecoder(const std::vector<std::uint8_t>& bytes) : bytes_(&bytes) {
        cinfo_.err = jpeg_std_error(&errors_.base);
        errors_.base.error_exit = onJpegError;
        errors_.base.emit_message = onJpegMessage;
        progress_.progress_monitor = onJpegProgress;
    }
    ~JpegDecoder() {
        if (created_) jpeg_destroy_decompress(&cinfo_);
    }
    JpegDecoder(const JpegDecoder&) = delete;
    JpegDecoder& operator=(const JpegDecoder&) = delete;

    j_decompress_ptr cinfo() { return &cinfo_; }
    JpegErrors& errors() { return errors_; }
    const std::vector<std::uint8_t>& bytes() const { return *bytes_; }
    jpeg_progress_mgr* progress() { return &progress_; }
    void markCreated() { created_ = true; }

    /// Bytes read so far, for messages.
    std::size_t position() const {
        if (!created_ || cinfo_.src == nullptr) return 0;
        return bytes_->size() - cinfo_.src->bytes_in_buffer;
    }

private:
    jpeg_decompress_struct cinfo_{};
    JpegErrors errors_{};
    jpeg_progress_mgr progress_{};
    const std::vector<std::uint8_t>* bytes_ = nullptr;
    bool created_ = false;
};

// libjpeg reports errors by longjmp to the setjmp of the function running,
// so the two steps below hold only trivially destructible state and return
// nullptr on success, the message on failure.

// Reads the header and starts a greyscale decompression.
const char* startDecoding(JpegDecoder& decoder) {
    j_decompress_ptr cinfo = decoder.cinfo();
    JpegErrors& errors = decoder.errors();
    if (setjmp(errors.jump)) return errors.message;
    jpeg_create_decompress(cinfo);  // fails (error_exit) only on a library version mismatch
    decoder.markCreated();
    cinfo->mem->max_memory_to_use = kMaxDecoderMemory;
    cinfo->progress = decoder.progress();
    jpeg_mem_src(cinfo, decoder.bytes().data(), static_cast<unsigned long>(decoder.bytes().size()));
    jpeg_read_header(cinfo, TRUE);
    if (cinfo->image_width > static_cast<unsigned>(detail::kMaxStillDimension) ||
        cinfo->image_height > static_cast<unsigned>(detail::kMaxStillDimension)) {
        std::snprintf(errors.message, sizeof errors.message, "%ux%u is too large (limit %dx%d)",
                      cinfo->image_width, cinfo->image_height, detail::kMaxStillDimension,
                      detail::kMaxStillDimension);
        return errors.message;
    }
    if (cinfo->jpeg_color_space == JCS_CMYK || cinfo->jpeg_color_space == JCS_YCCK) {
        std::snprintf(errors.message, sizeof errors.message,
                      "CMYK JPEG is not supported (expected greyscale, YCbCr or RGB)");
        return errors.message;
    }
    cinfo->out_color_space = JCS_GRAYSCALE;
    cinfo->dct_method = JDCT_ISLOW;
    jpeg_start_decompress(cinfo);
    return nullptr;
}

// Decodes every row into `pixels` (output_width x output_height).
const char* decodeRows(JpegDecoder& decoder, std::uint8_t* pixels) {
    j_decompress_ptr cinfo = decoder.cinfo();
    JpegErrors& errors = decoder.errors();
    if (setjmp(errors.jump)) return errors.message;
    while (cinfo->output_scanline < cinfo->output_height) {
        JSAMPROW row =
            pixels + static_cast<std::size_t>(cinfo->output_scanline) * cinfo->output_width;
        jpeg_read_scanlines(cinfo, &row, 1);
    }
    jpeg_finish_decompress(cinfo);
    return nullptr;
}

}  // namespace

bool StillImage::jpegSupported() { return true; }

StillImage StillImage::loadJpeg(const std::filesystem::path& file) {
    const std::vector<std::uint8_t> bytes = detail::readWholeFile(file);
    if (bytes.size() < 2 || bytes[0] != 0xFF || bytes[1] != 0xD8) {
        throw Error::atByte(file, 0,
                            bytes.empty() ? "empty file (expected a JPEG)"
                                          : "not a JPEG file (no start-of-image marker FF D8)");
    }
    JpegDecoder decoder(bytes);
    if (const char* failure = startDecoding(decoder)) {
        throw Error::atByte(file, decoder.position(), std::string("bad JPEG: ") + failure);
    }
    const int width = static_cast<int>(decoder.cinfo()->output_width);
    const int height = static_cast<int>(decoder.cinfo()->output_height);
    std::vector<std::uint8_t> pixels(static_cast<std::size_t>(width) *
                                     static_cast<std::size_t>(height));
    if (const char* failure = decodeRows(decoder, pixels.data())) {
        throw Error::atByte(file, decoder.position(), std::string("bad JPEG: ") + failure);
    }
    return StillImage(width, height, std::move(pixels));
}

}  // namespace marq::capture
