#pragma once
/// \file
/// The GLES2 backend's shaders. The mesh shader lights per vertex with the
/// formula of marq::gfx::lambert() so the software renderer and GL agree.

namespace marq::gfx::egl::shaders {

inline constexpr const char* kVideoVertex = R"(
attribute vec2 position;
varying vec2 texcoord;
void main() {
    texcoord = position * 0.5 + 0.5;
    gl_Position = vec4(position, 0.0, 1.0);
}
)";

// Luminance or luminance-alpha (YUYV: Y in the luminance byte): .r is Y.
inline constexpr const char* kVideoFragment = R"(
precision mediump float;
varying vec2 texcoord;
uniform sampler2D luma;
void main() {
    float y = texture2D(luma, texcoord).r;
    gl_FragColor = vec4(y, y, y, 1.0);
}
)";

inline constexpr const char* kMeshVertex = R"(
attribute vec3 position;
attribute vec3 normal;
attribute vec2 uv;
uniform mat4 clipFromModel;
uniform mat3 normalMatrix;
uniform vec4 diffuse;
uniform float ambient;
uniform vec3 towardsLight;
uniform float intensity;
varying vec4 color;
varying vec2 texcoord;
void main() {
    vec3 n = normalize(normalMatrix * normal);
    float light = min(1.0, ambient + (1.0 - ambient) * max(0.0, dot(n, towardsLight)) * intensity);
    color = vec4(diffuse.rgb * light, diffuse.a);
    texcoord = uv;
    gl_Position = clipFromModel * vec4(position, 1.0);
}
)";

inline constexpr const char* kMeshFragment = R"(
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
varying vec4 color;
varying vec2 texcoord;
uniform sampler2D colorTexture;
uniform bool textured;
void main() {
    gl_FragColor = textured ? color * texture2D(colorTexture, texcoord) : color;
}
)";

// Overlay rectangles: pixel positions, converted to NDC with rows down.
inline constexpr const char* kRectVertex = R"(
attribute vec2 position;
attribute vec3 rgb;
uniform vec2 pixelToNdc;
varying vec3 color;
void main() {
    color = rgb;
    gl_Position = vec4(position * pixelToNdc - 1.0, 0.0, 1.0);
}
)";

inline constexpr const char* kRectFragment = R"(
precision mediump float;
varying vec3 color;
void main() {
    gl_FragColor = vec4(color, 1.0);
}
)";

// The finished picture (the FBO's colour texture) into a window: texture
// row 0 is the picture's top row, a window's y runs up.
inline constexpr const char* kPresentVertex = R"(
attribute vec2 position;
varying vec2 texcoord;
void main() {
    texcoord = vec2(position.x * 0.5 + 0.5, 0.5 - position.y * 0.5);
    gl_Position = vec4(position, 0.0, 1.0);
}
)";

inline constexpr const char* kPresentFragment = R"(
precision mediump float;
varying vec2 texcoord;
uniform sampler2D picture;
void main() {
    gl_FragColor = vec4(texture2D(picture, texcoord).rgb, 1.0);
}
)";

}  // namespace marq::gfx::egl::shaders
