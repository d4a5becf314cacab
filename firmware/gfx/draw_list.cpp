#include "marq/gfx/draw_list.h"

namespace marq::gfx {

Mat4f projectionFor(const CameraModel& camera, int width, int height, DepthRange depth) {
    // The video is shown 1:1, so intrinsics are used at the output size.
    const CameraModel c = (camera.width > 0 && camera.height > 0 &&
                           (camera.width != width || camera.height != height))
                              ? camera.scaledTo(width, height)
                              : camera;
    const double w = width;
    const double h = height;
    const double n = depth.nearM;
    const double f = depth.farM;
    // Pixel (0,0)'s centre is image point (0,0) and window point (0.5,0.5).
    Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
    p(0, 0) = 2.0 * c.fx / w;
    p(0, 2) = 2.0 * (c.cx + 0.5) / w - 1.0;
    p(1, 1) = 2.0 * c.fy / h;
    p(1, 2) = 2.0 * (c.cy + 0.5) / h - 1.0;
    p(2, 2) = (f + n) / (f - n);
    p(2, 3) = -2.0 * f * n / (f - n);
    p(3, 2) = 1.0;
    return p.cast<float>();
}

}  // namespace marq::gfx
