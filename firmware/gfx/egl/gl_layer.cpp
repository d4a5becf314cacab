#include "egl/gl_layer.h"

namespace marq::gfx::egl {
namespace {

// Pixel positions to NDC with rows down (as the overlay rectangles); the
// texture holds the layer's 0xAARRGGBB words, which are B, G, R, A bytes in
// memory on the little-endian CPUs marq runs on, hence the swizzle.
constexpr const char* kLayerVertex = R"(
attribute vec2 position;
uniform vec2 pixelToNdc;
uniform vec2 pixelToUv;
varying vec2 uv;
void main() {
    uv = position * pixelToUv;
    gl_Position = vec4(position * pixelToNdc - 1.0, 0.0, 1.0);
}
)";

constexpr const char* kLayerFragment = R"(
precision mediump float;
varying vec2 uv;
uniform sampler2D layer;
void main() {
    gl_FragColor = texture2D(layer, uv).bgra;
}
)";

constexpr int kFloatsPerVertex = 2;
constexpr int kVerticesPerQuad = 6;

}  // namespace

GlLayer::GlLayer(int width, int height)
    : width_(width), height_(height), program_("widget layer", kLayerVertex, kLayerFragment) {
    // One quad per row at most: no growth while drawing.
    vertices_.reserve(static_cast<std::size_t>(height) * kVerticesPerQuad * kFloatsPerVertex);
}

GlLayer::~GlLayer() {
    if (texture_ != 0) glDeleteTextures(1, &texture_);
}

void GlLayer::upload(const LayerView& layer) {
    glActiveTexture(GL_TEXTURE0);
    if (texture_ == 0) glGenTextures(1, &texture_);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    const bool whole = layer.generation != generation_ || layer.width != textureWidth_ ||
                       layer.height != textureHeight_ || layer.stridePixels != layer.width;
    if (whole) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, layer.width, layer.height, 0, GL_RGBA,
                     GL_UNSIGNED_BYTE, nullptr);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        for (int y = 0; y < layer.height; ++y) {
            glTexSubImage2D(GL_TEXTURE_2D, 0, 0, y, layer.width, 1, GL_RGBA, GL_UNSIGNED_BYTE,
                            layer.pixels + static_cast<std::ptrdiff_t>(y) * layer.stridePixels);
        }
        generation_ = layer.generation;
        textureWidth_ = layer.width;
        textureHeight_ = layer.height;
    } else if (!layer.changed.empty()) {
        // Whole rows: contiguous in memory, so one call without
        // GL_EXT_unpack_subimage.
        const Rect& c = layer.changed;
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, c.y, layer.width, c.h, GL_RGBA, GL_UNSIGNED_BYTE,
                        layer.pixels + static_cast<std::ptrdiff_t>(c.y) * layer.stridePixels);
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
}

void GlLayer::draw(const LayerView& layer) {
    if (layer.pixels == nullptr || layer.width <= 0 || layer.height <= 0) return;
    upload(layer);
    vertices_.clear();
    const int rows = std::min(layer.height, height_);
    for (int y = 0; y < rows;) {
        const RowSpan span = layer.rows[static_cast<std::size_t>(y)];
        int end = y + 1;
        while (end < rows && layer.rows[static_cast<std::size_t>(end)].begin == span.begin &&
               layer.rows[static_cast<std::size_t>(end)].end == span.end) {
            ++end;
        }
        if (span.end > span.begin) {
            const auto x0 = static_cast<float>(span.begin);
            const auto x1 = static_cast<float>(std::min(span.end, width_));
            const auto y0 = static_cast<float>(y);
            const auto y1 = static_cast<float>(end);
            vertices_.insert(vertices_.end(), {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1});
        }
        y = end;
    }
    if (vertices_.empty()) return;
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glUseProgram(program_.id());
    glUniform2f(program_.uniform("pixelToNdc"), 2.0F / static_cast<float>(width_),
                2.0F / static_cast<float>(height_));
    glUniform2f(program_.uniform("pixelToUv"), 1.0F / static_cast<float>(layer.width),
                1.0F / static_cast<float>(layer.height));
    glUniform1i(program_.uniform("layer"), 0);
    const auto position = static_cast<GLuint>(program_.attribute("position"));
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glEnableVertexAttribArray(position);
    glVertexAttribPointer(position, 2, GL_FLOAT, GL_FALSE, 0, vertices_.data());
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices_.size() / kFloatsPerVertex));
    glDisableVertexAttribArray(position);
    glDisable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
}

}  // namespace marq::gfx::egl
