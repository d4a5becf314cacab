#pragma once
/// \file
/// The GLES2 renderer behind "egl" and "egl-kms" (egl/egl_compositor.h):
/// the render target (a framebuffer object with a depth buffer), the video
/// programs (one per plane layout), the GL copies of meshes and textures,
/// the rectangle batch and the widget layer. Needs a current GLES2 context
/// on the thread that constructs, draws and destroys it.

#include <GLES2/gl2.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include "egl/dmabuf_import.h"
#include "egl/egl_compositor.h"
#include "egl/gl_layer.h"
#include "egl/gl_program.h"
#include "egl/rect_batch.h"

namespace marq::gfx::egl {

struct GlMesh {
    GLuint vertices = 0;
    GLuint indices = 0;
    GLsizei indexCount = 0;
    GLenum indexType = GL_UNSIGNED_INT;
    std::size_t vertexCount = 0;
    std::uint64_t revision = 0;  ///< the Mesh's ContentStamp revision uploaded
    std::uint64_t lastUsedFrame = 0;
};

struct GlTexture {
    GLuint id = 0;
    std::uint64_t revision = 0;
    std::uint64_t lastUsedFrame = 0;
};

/// How the video's planes are laid out in textures; one video program each.
enum class VideoLayout {
    Grey,      ///< plane0 luminance (grey frames)
    Nv12,      ///< plane0 Y, plane1 luminance-alpha CbCr at half size
    I420,      ///< plane0 Y, plane1 Cb, plane2 Cr at half size
    Yuyv,      ///< plane0 luminance-alpha, one texel per byte pair (uploaded)
    YuyvGr88,  ///< plane0 GR88, one texel per byte pair (the imported dma-buf)
    Rgb,       ///< plane0 RGB (RGB24)
    Bgr,       ///< plane0 RGB holding B, G, R (BGR24)
    Rgb565,    ///< plane0 RGB 5_6_5
};
constexpr std::size_t kVideoLayouts = 8;

/// A texture holding one video plane, re-specified only when its shape changes.
struct PlaneTexture {
    GLuint id = 0;
    GLenum format = 0, type = 0;
    int width = 0, height = 0;
};

/// A frame: drawVideo() binds the render target and draws the video quad,
/// the draws go into the target, finish() shows it through the window
/// surface (egl-kms) or reads it back into memory.
class EglCompositor final : public GlesCompositor {
public:
    /// `context` must be current; its window, if any, shows the picture.
    EglCompositor(const CompositorConfig& config, std::unique_ptr<EglContext> context);
    ~EglCompositor() override;

    void drawVideo(const capture::Frame& frame) override;
    void drawMeshes(const DrawList& list) override;
    void drawRects(const RectList& rects) override;
    void drawLayer(const LayerView& layer) override { layer_.draw(layer); }
    FramebufferView finish() override;
    GlesVideoCounters videoCounters() const override;

private:
    // The first time each path is taken, not per frame.
    void logVideoPath(const capture::Frame& frame, bool imported);

    // The finished picture into the window, centred on black. The FBO's
    // rows run down the picture, a window's up the screen: the quad flips.
    void drawToWindow();

    /// The full-viewport quad with `texture` bound to `program`'s sampler:
    /// the window's copy of the picture.
    void drawTexturedQuad(const GlProgram& program, const char* sampler, GLuint texture);

    /// The full-viewport quad (quad_) with `program` in use and its textures
    /// bound.
    void drawViewportQuad(const GlProgram& program);

    /// The program of `layout`, compiled the first time a frame needs it.
    const GlProgram& videoProgram(VideoLayout layout);

    /// The full-viewport video quad: `first` on unit 0 (the uploaded or the
    /// imported first plane), the chroma planes on units 1 and 2.
    void drawVideoQuad(VideoLayout layout, GLuint first);

    void createTarget();

    /// Uploads the planes the layout needs (all but the first when it was
    /// imported) and says which layout the textures hold.
    VideoLayout uploadVideo(const capture::Frame& frame, bool firstImported);

    /// One plane into its texture: in one call when the rows are contiguous
    /// or GL_EXT_unpack_subimage can skip the padding, else row by row.
    void uploadPlane(PlaneTexture& texture, GLenum format, GLenum type, int w, int h,
                     int bytesPerTexel, const capture::Plane& plane);

    // GL copies of meshes and textures are made the first time they are
    // drawn, keyed by their ContentStamp id (never by address: a new mesh may
    // land where a destroyed one was), updated when the stamp's revision
    // moves (animated vertices) and deleted when unused (evictUnused).
    const GlMesh& meshFor(const Mesh& mesh);
    GLuint textureFor(const Texture& texture);
    void evictUnused();

    int width_, height_;
    std::unique_ptr<EglContext> context_;
    EglContext& egl_;
    GlProgram meshProgram_, rectProgram_, presentProgram_;
    std::array<std::optional<GlProgram>, kVideoLayouts> videoPrograms_;
    RectBatch rects_;
    GlLayer layer_;
    std::optional<Mat4f> projection_;
    MemoryFramebuffer picture_;
    std::vector<std::uint8_t> readback_;
    GLuint framebuffer_ = 0, colorTexture_ = 0, depthBuffer_ = 0, quad_ = 0;
    std::array<PlaneTexture, 3> planes_;  ///< the video's uploaded planes
    bool elementIndexUint_ = false;
    bool unpackSubimage_ = false;
    std::unordered_map<std::uint64_t, GlMesh> meshes_;       ///< by Mesh::stamp.id()
    std::unordered_map<std::uint64_t, GlTexture> textures_;  ///< by Texture::stamp.id()
    std::uint64_t frame_ = 0;                                ///< finish() calls so far
    std::vector<std::uint16_t> shortIndices_;
    std::vector<std::uint8_t> rgba_;
    bool loggedImport_ = false, loggedUpload_ = false;
    GlesVideoCounters counters_;
    // Last member: its textures go before the context does.
    DmabufImporter importer_;
};

}  // namespace marq::gfx::egl
