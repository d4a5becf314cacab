#include "kms/dumb_buffer.h"

#include <drm_fourcc.h>
#include <sys/mman.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <cerrno>
#include <string>

#include "marq/base/error.h"

namespace marq::gfx::kms {

DumbBuffer::DumbBuffer(int fd, int width, int height, std::uint32_t format) : fd_(fd) {
    drm_mode_create_dumb create{};
    create.width = static_cast<std::uint32_t>(width);
    create.height = static_cast<std::uint32_t>(height);
    create.bpp = 32;
    if (drmIoctl(fd, DRM_IOCTL_MODE_CREATE_DUMB, &create) != 0) {
        throw Error::fromErrno("kms: creating a " + std::to_string(width) + "x" +
                                   std::to_string(height) + " dumb buffer",
                               errno);
    }
    handle_ = create.handle;
    size_ = create.size;
    const std::uint32_t handles[4] = {handle_, 0, 0, 0};
    const std::uint32_t pitches[4] = {create.pitch, 0, 0, 0};
    const std::uint32_t offsets[4] = {0, 0, 0, 0};
    if (drmModeAddFB2(fd, create.width, create.height, format, handles, pitches, offsets,
                      &framebufferId_, 0) != 0) {
        const int err = errno;
        drm_mode_destroy_dumb destroy{handle_};
        drmIoctl(fd, DRM_IOCTL_MODE_DESTROY_DUMB, &destroy);
        throw Error::fromErrno(std::string("kms: drmModeAddFB2 (") +
                                   (format == DRM_FORMAT_ARGB8888 ? "ARGB8888" : "XRGB8888") + ")",
                               err);
    }
    drm_mode_map_dumb map{};
    map.handle = handle_;
    if (drmIoctl(fd, DRM_IOCTL_MODE_MAP_DUMB, &map) == 0) {
        map_ = mmap(nullptr, size_, PROT_READ | PROT_WRITE, MAP_SHARED, fd,
                    static_cast<off_t>(map.offset));
    }
    if (map_ == nullptr || map_ == MAP_FAILED) {
        const int err = errno;
        map_ = nullptr;
        drmModeRmFB(fd, framebufferId_);
        drm_mode_destroy_dumb destroy{handle_};
        drmIoctl(fd, DRM_IOCTL_MODE_DESTROY_DUMB, &destroy);
        throw Error::fromErrno("kms: mapping the dumb buffer", err);
    }
    view_ = {static_cast<Xrgb*>(map_), width, height, static_cast<int>(create.pitch / 4)};
}

DumbBuffer::~DumbBuffer() {
    if (map_ != nullptr) munmap(map_, size_);
    drmModeRmFB(fd_, framebufferId_);
    drm_mode_destroy_dumb destroy{handle_};
    drmIoctl(fd_, DRM_IOCTL_MODE_DESTROY_DUMB, &destroy);
}

}  // namespace marq::gfx::kms
