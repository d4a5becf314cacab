#include "egl/egl_compositor.h"

#include <GLES2/gl2.h>
#include <GLES2/gl2ext.h>

#include <string>
#include <utility>

#include "egl/egl_backend.h"
#include "egl/headless_egl.h"
#include "egl/shaders.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "paint/video.h"

namespace marq::gfx::egl {
namespace {

const char* layoutDefines(VideoLayout layout) {
    switch (layout) {
        case VideoLayout::Grey: return "#define MARQ_VIDEO_GREY 1\n";
        case VideoLayout::Nv12: return "#define MARQ_VIDEO_NV12 1\n";
        case VideoLayout::I420: return "#define MARQ_VIDEO_I420 1\n";
        case VideoLayout::Yuyv: return "#define MARQ_VIDEO_YUYV 1\n#define MARQ_YUYV_CHROMA a\n";
        case VideoLayout::YuyvGr88:
            return "#define MARQ_VIDEO_YUYV 1\n#define MARQ_YUYV_CHROMA g\n";
        case VideoLayout::Rgb: return "#define MARQ_VIDEO_RGB 1\n#define MARQ_RGB_SWIZZLE rgb\n";
        case VideoLayout::Bgr: return "#define MARQ_VIDEO_RGB 1\n#define MARQ_RGB_SWIZZLE bgr\n";
        case VideoLayout::Rgb565: return "#define MARQ_VIDEO_RGB565 1\n";
    }
    return "";
}

/// The video fragment shader for `layout`, with the CPU's BT.601 matrix.
std::string videoFragmentSource(VideoLayout layout) {
    using M = raster::Bt601Q13;
    static_assert(M::kShift == 13 && M::kHalf == 4096, "kVideoFragment divides by 8192");
    const auto define = [](const char* name, int value) {
        return std::string("#define ") + name + " " + std::to_string(value) + ".0\n";
    };
    return layoutDefines(layout) + define("MARQ_KY", M::kY) + define("MARQ_KCR_R", M::kCrToR) +
           define("MARQ_KCB_G", M::kCbToG) + define("MARQ_KCR_G", M::kCrToG) +
           define("MARQ_KCB_B", M::kCbToB) + shaders::kVideoFragment;
}

// GL copies not drawn for this many frames are deleted: content that went
// away (a scene unloaded) does not hold GPU memory for the compositor's life.
constexpr std::uint64_t kEvictAfterFrames = 120;

}  // namespace

EglCompositor::EglCompositor(const CompositorConfig& config, std::unique_ptr<EglContext> context)
    : width_(config.width),
      height_(config.height),
      context_(std::move(context)),
      egl_(*context_),
      meshProgram_("mesh", shaders::kMeshVertex, shaders::kMeshFragment),
      rectProgram_("overlay", shaders::kRectVertex, shaders::kRectFragment),
      presentProgram_("present", shaders::kPresentVertex, shaders::kPresentFragment),
      rects_(config.width, config.height, rectProgram_),
      layer_(config.width, config.height),
      picture_(config.width, config.height),
      readback_(static_cast<std::size_t>(config.width) * config.height * 4),
      importer_(egl_) {
    if (config.camera) projection_ = projectionFor(*config.camera, width_, height_);
    elementIndexUint_ = egl_.hasGlExtension("GL_OES_element_index_uint");
    unpackSubimage_ = egl_.hasGlExtension("GL_EXT_unpack_subimage");
    createTarget();
    MARQ_LOG(Info) << "egl compositor: " << egl_.renderer() << " (" << egl_.platform() << "), "
                   << width_ << "x" << height_ << ", dma-buf import "
                   << (importer_.available()
                           ? "offered"
                           : "not offered (" + importer_.unavailableReason() + ")")
                   << (egl_.hasWindow() ? "; shown through the window surface" : "");
}

EglCompositor::~EglCompositor() {
    for (auto& [mesh, gl] : meshes_) {
        glDeleteBuffers(1, &gl.vertices);
        glDeleteBuffers(1, &gl.indices);
    }
    for (auto& [id, texture] : textures_) glDeleteTextures(1, &texture.id);
    for (PlaneTexture& plane : planes_) glDeleteTextures(1, &plane.id);
    glDeleteTextures(1, &colorTexture_);
    glDeleteRenderbuffers(1, &depthBuffer_);
    glDeleteFramebuffers(1, &framebuffer_);
    glDeleteBuffers(1, &quad_);
}

void EglCompositor::drawVideo(const capture::Frame& frame) {
    raster::checkVideoFrame(frame, width_, height_);
    egl_.beginFrame();
    // The importer gives the first plane: all of grey and YUYV, the Y
    // plane of NV12 and I420 (their chroma is uploaded beside it). An
    // odd-width YUYV image would lack its last Cr texel; packed RGB is
    // never imported.
    const bool importable = !capture::isPackedRgb(frame.format) &&
                            !(frame.format == capture::PixelFormat::Yuyv && frame.width % 2 != 0);
    const GLuint imported = importable ? importer_.textureFor(frame) : 0;
    if (imported != 0) {
        ++counters_.imported;
    } else {
        ++counters_.uploaded;
    }
    logVideoPath(frame, imported != 0);
    const VideoLayout layout = uploadVideo(frame, imported);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glViewport(0, 0, width_, height_);
    glDepthMask(GL_TRUE);
    glClear(GL_DEPTH_BUFFER_BIT);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    drawVideoQuad(layout, imported != 0 ? imported : planes_[0].id);
}

GlesVideoCounters EglCompositor::videoCounters() const {
    GlesVideoCounters counters = counters_;
    counters.importOffered = importer_.available();
    return counters;
}

void EglCompositor::drawMeshes(const DrawList& list) {
    if (!projection_ && !list.projection) return;
    const Mat4f& projection = list.projection ? *list.projection : *projection_;
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    // Rows go down in NDC y (see projectionFor), which mirrors the
    // picture: counter-clockwise faces appear clockwise.
    glFrontFace(GL_CW);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glUseProgram(meshProgram_.id());
    const Vec3f& l = list.light.towardsLight;
    glUniform3f(meshProgram_.uniform("towardsLight"), l.x(), l.y(), l.z());
    glUniform1f(meshProgram_.uniform("intensity"), list.light.intensity);
    glUniform1i(meshProgram_.uniform("colorTexture"), 0);
    const auto position = static_cast<GLuint>(meshProgram_.attribute("position"));
    const auto normal = static_cast<GLuint>(meshProgram_.attribute("normal"));
    const auto uv = static_cast<GLuint>(meshProgram_.attribute("uv"));
    glEnableVertexAttribArray(position);
    glEnableVertexAttribArray(normal);
    glEnableVertexAttribArray(uv);
    for (const DrawItem& item : list.items) {
        if (item.mesh == nullptr || item.mesh->indices.empty()) continue;
        const GlMesh& mesh = meshFor(*item.mesh);
        const Mat4f clipFromModel = projection * item.modelView;
        const Eigen::Matrix3f normalMatrix = item.modelView.topLeftCorner<3, 3>();
        glUniformMatrix4fv(meshProgram_.uniform("clipFromModel"), 1, GL_FALSE,
                           clipFromModel.data());
        glUniformMatrix3fv(meshProgram_.uniform("normalMatrix"), 1, GL_FALSE, normalMatrix.data());
        const Material& m = item.material;
        glUniform4f(meshProgram_.uniform("diffuse"), m.diffuse.x(), m.diffuse.y(), m.diffuse.z(),
                    m.diffuse.w());
        glUniform1f(meshProgram_.uniform("ambient"), m.ambient);
        const bool textured = m.texture != nullptr && m.texture->width > 0;
        glUniform1i(meshProgram_.uniform("textured"), textured ? 1 : 0);
        if (textured) {
            glActiveTexture(GL_TEXTURE0);
            glBindTexture(GL_TEXTURE_2D, textureFor(*m.texture));
        }
        if (textured || m.diffuse.w() < 1.0F) {
            glEnable(GL_BLEND);
        } else {
            glDisable(GL_BLEND);
        }
        glBindBuffer(GL_ARRAY_BUFFER, mesh.vertices);
        glVertexAttribPointer(position, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                              reinterpret_cast<const void*>(offsetof(Vertex, position)));
        glVertexAttribPointer(normal, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                              reinterpret_cast<const void*>(offsetof(Vertex, normal)));
        glVertexAttribPointer(uv, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                              reinterpret_cast<const void*>(offsetof(Vertex, uv)));
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh.indices);
        glDrawElements(GL_TRIANGLES, mesh.indexCount, mesh.indexType, nullptr);
    }
    glDisableVertexAttribArray(position);
    glDisableVertexAttribArray(normal);
    glDisableVertexAttribArray(uv);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
}

void EglCompositor::drawRects(const RectList& rects) {
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    rects_.draw(rects);
}

FramebufferView EglCompositor::finish() {
    evictUnused();
    if (egl_.hasWindow()) {
        drawToWindow();
        const FramebufferView shown = egl_.present();
        glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
        if (shown.pixels != nullptr) return shown;
    }
    // Row 0 of the FBO is picture row 0 (rows go down in NDC y), so the
    // read-back needs no flip.
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, readback_.data());
    const FramebufferView view = picture_.view();
    const std::uint8_t* p = readback_.data();
    for (int y = 0; y < height_; ++y) {
        Xrgb* row = &view.at(0, y);
        for (int x = 0; x < width_; ++x, p += 4) row[x] = rgb(p[0], p[1], p[2]);
    }
    return view;
}

void EglCompositor::logVideoPath(const capture::Frame& frame, bool imported) {
    bool& logged = imported ? loggedImport_ : loggedUpload_;
    if (logged) return;
    logged = true;
    if (imported) {
        MARQ_LOG(Info) << "egl compositor: video imported from the capture's dma-buf "
                          "(EGLImage per buffer, no copy"
                       << (frame.planeCount > 1 ? "; the chroma planes are uploaded" : "") << ")";
        return;
    }
    const char* why = !importer_.available()               ? importer_.unavailableReason().c_str()
                      : capture::isPackedRgb(frame.format) ? "packed RGB is not imported"
                      : frame.format == capture::PixelFormat::Yuyv && frame.width % 2 != 0
                          ? "odd-width YUYV is not imported"
                      : frame.luma().dmabufFd < 0 ? "the frame has no dma-buf"
                                                  : "the driver refused the buffer";
    MARQ_LOG(Info) << "egl compositor: video uploaded per frame (" << why << ")";
}

void EglCompositor::drawToWindow() {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, egl_.windowWidth(), egl_.windowHeight());
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const int left = (egl_.windowWidth() - width_) / 2;
    const int top = (egl_.windowHeight() - height_) / 2;
    glViewport(left, egl_.windowHeight() - top - height_, width_, height_);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    drawTexturedQuad(presentProgram_, "picture", colorTexture_);
}

void EglCompositor::drawTexturedQuad(const GlProgram& program, const char* sampler,
                                     GLuint texture) {
    glUseProgram(program.id());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, texture);
    glUniform1i(program.uniform(sampler), 0);
    drawViewportQuad(program);
}

void EglCompositor::drawViewportQuad(const GlProgram& program) {
    const auto position = static_cast<GLuint>(program.attribute("position"));
    glBindBuffer(GL_ARRAY_BUFFER, quad_);
    glEnableVertexAttribArray(position);
    glVertexAttribPointer(position, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glDisableVertexAttribArray(position);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
}

const GlProgram& EglCompositor::videoProgram(VideoLayout layout) {
    std::optional<GlProgram>& program = videoPrograms_[static_cast<std::size_t>(layout)];
    if (!program) {
        const std::string fragment = videoFragmentSource(layout);
        program.emplace("video", shaders::kVideoVertex, fragment.c_str());
    }
    return *program;
}

void EglCompositor::drawVideoQuad(VideoLayout layout, GLuint first) {
    const GlProgram& program = videoProgram(layout);
    glUseProgram(program.id());
    const int chromaWidth = (width_ + 1) / 2;
    const int chromaHeight = (height_ + 1) / 2;
    glUniform2f(program.uniform("chromaScale"),
                static_cast<float>(width_) / static_cast<float>(2 * chromaWidth),
                static_cast<float>(height_) / static_cast<float>(2 * chromaHeight));
    glUniform2f(program.uniform("yuyvWidths"), static_cast<float>(width_),
                static_cast<float>(2 * chromaWidth));
    const int planes = layout == VideoLayout::Nv12 ? 2 : layout == VideoLayout::I420 ? 3 : 1;
    static constexpr std::array<const char*, 3> kSamplers = {"plane0", "plane1", "plane2"};
    for (int p = planes - 1; p >= 0; --p) {
        glActiveTexture(static_cast<GLenum>(GL_TEXTURE0 + p));
        glBindTexture(GL_TEXTURE_2D, p == 0 ? first : planes_[static_cast<std::size_t>(p)].id);
        glUniform1i(program.uniform(kSamplers[static_cast<std::size_t>(p)]), p);
    }
    drawViewportQuad(program);
}

void EglCompositor::createTarget() {
    glGenTextures(1, &colorTexture_);
    glBindTexture(GL_TEXTURE_2D, colorTexture_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, width_, height_, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glGenRenderbuffers(1, &depthBuffer_);
    glBindRenderbuffer(GL_RENDERBUFFER, depthBuffer_);
    glRenderbufferStorage(
        GL_RENDERBUFFER,
        egl_.hasGlExtension("GL_OES_depth24") ? GL_DEPTH_COMPONENT24_OES : GL_DEPTH_COMPONENT16,
        width_, height_);
    glGenFramebuffers(1, &framebuffer_);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colorTexture_, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depthBuffer_);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        throw Error("GLES2: the " + std::to_string(width_) + "x" + std::to_string(height_) +
                    " render target is incomplete (status " + std::to_string(status) + ")");
    }
    for (PlaneTexture& plane : planes_) glGenTextures(1, &plane.id);
    const std::array<float, 8> quad = {-1, -1, 1, -1, -1, 1, 1, 1};
    glGenBuffers(1, &quad_);
    glBindBuffer(GL_ARRAY_BUFFER, quad_);
    glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
}

VideoLayout EglCompositor::uploadVideo(const capture::Frame& frame, bool firstImported) {
    using capture::PixelFormat;
    const int chromaWidth = (width_ + 1) / 2;
    const int chromaHeight = (height_ + 1) / 2;
    const capture::Plane& first = frame.planes[0];
    const auto upload = [&](std::size_t plane, GLenum format, GLenum type, int w, int h,
                            int bytesPerTexel, const capture::Plane& source) {
        uploadPlane(planes_[plane], format, type, w, h, bytesPerTexel, source);
    };
    switch (frame.format) {
        case PixelFormat::Grey:
            // Any luminance view: YUYV memory labelled grey has Y in .r of
            // a luminance-alpha texel, as an uploaded YUYV frame.
            if (!firstImported) {
                const bool pairs = first.pixelStep == 2;
                upload(0, pairs ? GL_LUMINANCE_ALPHA : GL_LUMINANCE, GL_UNSIGNED_BYTE, width_,
                       height_, pairs ? 2 : 1, first);
            }
            return VideoLayout::Grey;
        case PixelFormat::Nv12:
            if (!firstImported)
                upload(0, GL_LUMINANCE, GL_UNSIGNED_BYTE, width_, height_, 1, first);
            upload(1, GL_LUMINANCE_ALPHA, GL_UNSIGNED_BYTE, chromaWidth, chromaHeight, 2,
                   frame.planes[1]);
            return VideoLayout::Nv12;
        case PixelFormat::Yuv420:
            if (!firstImported)
                upload(0, GL_LUMINANCE, GL_UNSIGNED_BYTE, width_, height_, 1, first);
            upload(1, GL_LUMINANCE, GL_UNSIGNED_BYTE, chromaWidth, chromaHeight, 1,
                   frame.planes[1]);
            upload(2, GL_LUMINANCE, GL_UNSIGNED_BYTE, chromaWidth, chromaHeight, 1,
                   frame.planes[2]);
            return VideoLayout::I420;
        case PixelFormat::Yuyv:
            if (firstImported) return VideoLayout::YuyvGr88;
            // An odd width's last pair is whole in memory (checkVideoFrame).
            upload(0, GL_LUMINANCE_ALPHA, GL_UNSIGNED_BYTE, 2 * chromaWidth, height_, 2, first);
            return VideoLayout::Yuyv;
        case PixelFormat::Rgb24:
        case PixelFormat::Bgr24:
            upload(0, GL_RGB, GL_UNSIGNED_BYTE, width_, height_, 3, first);
            return frame.format == PixelFormat::Rgb24 ? VideoLayout::Rgb : VideoLayout::Bgr;
        case PixelFormat::Rgb565:
            upload(0, GL_RGB, GL_UNSIGNED_SHORT_5_6_5, width_, height_, 2, first);
            return VideoLayout::Rgb565;
    }
    return VideoLayout::Grey;
}

void EglCompositor::uploadPlane(PlaneTexture& texture, GLenum format, GLenum type, int w, int h,
                                int bytesPerTexel, const capture::Plane& plane) {
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, texture.id);
    if (texture.format != format || texture.type != type || texture.width != w ||
        texture.height != h) {
        glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(format), w, h, 0, format, type, nullptr);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        texture.format = format;
        texture.type = type;
        texture.width = w;
        texture.height = h;
    }
    if (plane.stride == w * bytesPerTexel) {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, format, type, plane.data);
    } else if (unpackSubimage_ && plane.stride % bytesPerTexel == 0) {
        glPixelStorei(GL_UNPACK_ROW_LENGTH_EXT, plane.stride / bytesPerTexel);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, format, type, plane.data);
        glPixelStorei(GL_UNPACK_ROW_LENGTH_EXT, 0);
    } else {
        for (int y = 0; y < h; ++y) {
            glTexSubImage2D(GL_TEXTURE_2D, 0, 0, y, w, 1, format, type,
                            plane.data + static_cast<std::ptrdiff_t>(y) * plane.stride);
        }
    }
}

const GlMesh& EglCompositor::meshFor(const Mesh& mesh) {
    const auto found = meshes_.find(mesh.stamp.id());
    if (found != meshes_.end() && found->second.revision == mesh.stamp.revision() &&
        found->second.vertexCount == mesh.vertices.size() &&
        found->second.indexCount == static_cast<GLsizei>(mesh.indices.size())) {
        found->second.lastUsedFrame = frame_;
        return found->second;
    }
    GlMesh& gl = found != meshes_.end() ? found->second : meshes_[mesh.stamp.id()];
    if (gl.vertices == 0) glGenBuffers(1, &gl.vertices);
    if (gl.indices == 0) glGenBuffers(1, &gl.indices);
    glBindBuffer(GL_ARRAY_BUFFER, gl.vertices);
    const auto vertexBytes = static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(Vertex));
    if (gl.vertexCount == mesh.vertices.size() && gl.revision != mesh.stamp.revision()) {
        // Same size, new content (a morph): update in place.
        glBufferSubData(GL_ARRAY_BUFFER, 0, vertexBytes, mesh.vertices.data());
    } else {
        glBufferData(GL_ARRAY_BUFFER, vertexBytes, mesh.vertices.data(),
                     mesh.stamp.revision() > 0 ? GL_DYNAMIC_DRAW : GL_STATIC_DRAW);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gl.indices);
    if (elementIndexUint_) {
        glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                     static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
                     mesh.indices.data(), GL_STATIC_DRAW);
        gl.indexType = GL_UNSIGNED_INT;
    } else {
        if (mesh.vertices.size() > 65536) {
            throw Error("GLES2: a mesh of " + std::to_string(mesh.vertices.size()) +
                        " vertices needs GL_OES_element_index_uint, which this GPU lacks");
        }
        shortIndices_.assign(mesh.indices.begin(), mesh.indices.end());
        glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                     static_cast<GLsizeiptr>(shortIndices_.size() * sizeof(std::uint16_t)),
                     shortIndices_.data(), GL_STATIC_DRAW);
        gl.indexType = GL_UNSIGNED_SHORT;
    }
    gl.indexCount = static_cast<GLsizei>(mesh.indices.size());
    gl.vertexCount = mesh.vertices.size();
    gl.revision = mesh.stamp.revision();
    gl.lastUsedFrame = frame_;
    return gl;
}

GLuint EglCompositor::textureFor(const Texture& texture) {
    const auto found = textures_.find(texture.stamp.id());
    if (found != textures_.end() && found->second.revision == texture.stamp.revision()) {
        found->second.lastUsedFrame = frame_;
        return found->second.id;
    }
    GlTexture& gl = found != textures_.end() ? found->second : textures_[texture.stamp.id()];
    rgba_.resize(texture.texels.size() * 4);
    for (std::size_t i = 0; i < texture.texels.size(); ++i) {
        const Argb t = texture.texels[i];
        rgba_[i * 4 + 0] = static_cast<std::uint8_t>(t >> 16);
        rgba_[i * 4 + 1] = static_cast<std::uint8_t>(t >> 8);
        rgba_[i * 4 + 2] = static_cast<std::uint8_t>(t);
        rgba_[i * 4 + 3] = static_cast<std::uint8_t>(t >> 24);
    }
    if (gl.id == 0) glGenTextures(1, &gl.id);
    glBindTexture(GL_TEXTURE_2D, gl.id);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, texture.width, texture.height, 0, GL_RGBA,
                 GL_UNSIGNED_BYTE, rgba_.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    // GLES2 repeats only power-of-two textures.
    const bool pot =
        (texture.width & (texture.width - 1)) == 0 && (texture.height & (texture.height - 1)) == 0;
    const GLint wrap = pot ? GL_REPEAT : GL_CLAMP_TO_EDGE;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
    gl.revision = texture.stamp.revision();
    gl.lastUsedFrame = frame_;
    return gl.id;
}

void EglCompositor::evictUnused() {
    std::size_t evicted = 0;
    for (auto it = meshes_.begin(); it != meshes_.end();) {
        if (frame_ - it->second.lastUsedFrame < kEvictAfterFrames) {
            ++it;
            continue;
        }
        glDeleteBuffers(1, &it->second.vertices);
        glDeleteBuffers(1, &it->second.indices);
        it = meshes_.erase(it);
        ++evicted;
    }
    for (auto it = textures_.begin(); it != textures_.end();) {
        if (frame_ - it->second.lastUsedFrame < kEvictAfterFrames) {
            ++it;
            continue;
        }
        glDeleteTextures(1, &it->second.id);
        it = textures_.erase(it);
        ++evicted;
    }
    if (evicted > 0) {
        MARQ_LOG(Debug) << "egl compositor: deleted " << evicted
                        << " GL meshes/textures not drawn for " << kEvictAfterFrames << " frames";
    }
    ++frame_;
}

}  // namespace marq::gfx::egl

namespace marq::gfx {

std::unique_ptr<GlesCompositor> createEglCompositor(const CompositorConfig& config) {
    return std::make_unique<egl::EglCompositor>(config, std::make_unique<egl::HeadlessEgl>());
}

std::unique_ptr<GlesCompositor> createEglCompositor(const CompositorConfig& config,
                                                    std::unique_ptr<egl::EglContext> context) {
    return std::make_unique<egl::EglCompositor>(config, std::move(context));
}

}  // namespace marq::gfx
