#pragma once
/// \file
/// The GLES2 backend's shaders. The mesh shader lights per vertex with the
/// formula of marq::gfx::lambert() so the software renderer and GL agree.

namespace marq::gfx::egl::shaders {

// The video quad. chromaScale maps the picture's texture coordinate to a
// half-size chroma plane's so that pixel x samples chroma texel x/2 (at
// x/2 + 0.25 texels, well inside it) for odd widths too, whose chroma
// planes are (width + 1) / 2 wide.
inline constexpr const char* kVideoVertex = R"(
attribute vec2 position;
uniform vec2 chromaScale;
varying vec2 texcoord;
varying vec2 chromaTexcoord;
void main() {
    texcoord = position * 0.5 + 0.5;
    chromaTexcoord = texcoord * chromaScale;
    gl_Position = vec4(position, 0.0, 1.0);
}
)";

// The video background, one program per layout: the compositor prepends
// "#define MARQ_VIDEO_<LAYOUT>" and the BT.601 limited-range matrix's Q13
// coefficients (MARQ_KY, MARQ_KCR_R, MARQ_KCB_G, MARQ_KCR_G, MARQ_KCB_B
// from raster::Bt601Q13, paint/video.h). With highp the shader repeats the
// CPU's integer arithmetic exactly: texels are turned back into their bytes,
// every term is an integer below 2^24 (exact in a float's 24-bit mantissa)
// and floor(sum / 8192) is the CPU's arithmetic shift, so the software and
// GL backends give the same bytes. Without highp (GPUs with mediump-only
// fragment shaders) it is the real-valued matrix, within 1 of it.
// Layouts: GREY (plane0 .r is Y), NV12 (plane0 Y, plane1 luminance-alpha
// CbCr at half size), I420 (plane0 Y, plane1 Cb, plane2 Cr at half size),
// YUYV (plane0 one texel per byte pair, Y in .r, the pair's Cb/Cr in
// MARQ_YUYV_CHROMA: .a uploaded as luminance-alpha, .g imported as GR88),
// RGB (plane0 RGB, MARQ_RGB_SWIZZLE rgb or bgr), RGB565 (plane0 5_6_5).
inline constexpr const char* kVideoFragment = R"(
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#define MARQ_EXACT 1
#else
precision mediump float;
#endif
varying vec2 texcoord;
varying vec2 chromaTexcoord;
uniform sampler2D plane0;
uniform sampler2D plane1;
uniform sampler2D plane2;
// YUYV: the picture's width in pixels and plane0's in texels.
uniform vec2 yuyvWidths;

float byteOf(float unit) {
    return floor(unit * 255.0 + 0.5);
}

vec3 bt601(float y, float cb, float cr) {
    cb -= 128.0;
    cr -= 128.0;
#ifdef MARQ_EXACT
    float luma = MARQ_KY * (y - 16.0) + 4096.0;
    vec3 sum = luma + vec3(MARQ_KCR_R * cr, -MARQ_KCB_G * cb - MARQ_KCR_G * cr, MARQ_KCB_B * cb);
    return clamp(floor(sum / 8192.0), 0.0, 255.0) / 255.0;
#else
    // mediump reaches only 2^14: the coefficients scaled down first.
    const float scale = 1.0 / 8192.0;
    vec3 rgb = MARQ_KY * scale * (y - 16.0) +
               vec3(MARQ_KCR_R * scale * cr, -MARQ_KCB_G * scale * cb - MARQ_KCR_G * scale * cr,
                    MARQ_KCB_B * scale * cb);
    return clamp(rgb, 0.0, 255.0) / 255.0;
#endif
}

void main() {
#if defined(MARQ_VIDEO_GREY)
    float y = texture2D(plane0, texcoord).r;
    gl_FragColor = vec4(y, y, y, 1.0);
#elif defined(MARQ_VIDEO_NV12)
    vec4 cbcr = texture2D(plane1, chromaTexcoord);
    gl_FragColor =
        vec4(bt601(byteOf(texture2D(plane0, texcoord).r), byteOf(cbcr.r), byteOf(cbcr.a)), 1.0);
#elif defined(MARQ_VIDEO_I420)
    gl_FragColor = vec4(bt601(byteOf(texture2D(plane0, texcoord).r),
                              byteOf(texture2D(plane1, chromaTexcoord).r),
                              byteOf(texture2D(plane2, chromaTexcoord).r)),
                        1.0);
#elif defined(MARQ_VIDEO_YUYV)
    float x = floor(texcoord.x * yuyvWidths.x);
    float pair = x - mod(x, 2.0);
    float y = texture2D(plane0, vec2((x + 0.5) / yuyvWidths.y, texcoord.y)).r;
    float cb = texture2D(plane0, vec2((pair + 0.5) / yuyvWidths.y, texcoord.y)).MARQ_YUYV_CHROMA;
    float cr = texture2D(plane0, vec2((pair + 1.5) / yuyvWidths.y, texcoord.y)).MARQ_YUYV_CHROMA;
    gl_FragColor = vec4(bt601(byteOf(y), byteOf(cb), byteOf(cr)), 1.0);
#elif defined(MARQ_VIDEO_RGB)
    gl_FragColor = vec4(texture2D(plane0, texcoord).MARQ_RGB_SWIZZLE, 1.0);
#elif defined(MARQ_VIDEO_RGB565)
    vec3 texel = texture2D(plane0, texcoord).rgb;
#ifdef MARQ_EXACT
    // round(c * 255 / max) from the 5/6-bit value, as raster::rgb565ToXrgb,
    // whatever the driver stores the texture as.
    vec3 bits = floor(texel * vec3(31.0, 63.0, 31.0) + 0.5);
    texel = floor((bits * vec3(527.0, 259.0, 527.0) + vec3(23.0, 33.0, 23.0)) / 64.0) / 255.0;
#endif
    gl_FragColor = vec4(texel, 1.0);
#endif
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
