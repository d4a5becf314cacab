#pragma once
/// \file
/// One DRM device opened for atomic modesetting: the first connected
/// connector, its preferred mode, a CRTC that can drive it and that CRTC's
/// primary plane, with every property id resolved once (as kmscube does).

#include <xf86drmMode.h>

#include <cstdint>
#include <string>

namespace marq::gfx::kms {

struct PlaneProperties {
    std::uint32_t fbId = 0, crtcId = 0, srcX = 0, srcY = 0, srcW = 0, srcH = 0, crtcX = 0,
                  crtcY = 0, crtcW = 0, crtcH = 0;
};

class KmsDevice {
public:
    /// `path` empty: the first /dev/dri/cardN with a connected display.
    /// Throws marq::Error saying what is missing (no device, no atomic
    /// support, no connected connector, no usable plane).
    explicit KmsDevice(const std::string& path);
    ~KmsDevice();
    KmsDevice(const KmsDevice&) = delete;
    KmsDevice& operator=(const KmsDevice&) = delete;

    int fd() const { return fd_; }
    const std::string& path() const { return path_; }
    const std::string& driver() const { return driver_; }
    const std::string& connectorName() const { return connectorName_; }
    const drmModeModeInfo& mode() const { return mode_; }
    /// Nominal refresh period of the mode, nanoseconds.
    double framePeriodNs() const;

    std::uint32_t connectorId() const { return connectorId_; }
    std::uint32_t crtcId() const { return crtcId_; }
    std::uint32_t primaryPlaneId() const { return planeId_; }
    std::uint32_t connectorCrtcProperty() const { return connectorCrtcProperty_; }
    std::uint32_t crtcModeProperty() const { return crtcModeProperty_; }
    std::uint32_t crtcActiveProperty() const { return crtcActiveProperty_; }
    const PlaneProperties& planeProperties() const { return planeProperties_; }
    /// Overlay planes this CRTC could use (vkms: with enable_overlay=1).
    int overlayPlaneCount() const { return overlayPlanes_; }

private:
    bool open(const std::string& path, std::string& whyNot);
    bool choosePipe(std::string& whyNot);

    int fd_ = -1;
    std::string path_, driver_, connectorName_;
    drmModeModeInfo mode_{};
    std::uint32_t connectorId_ = 0, crtcId_ = 0, planeId_ = 0;
    std::uint32_t connectorCrtcProperty_ = 0, crtcModeProperty_ = 0, crtcActiveProperty_ = 0;
    PlaneProperties planeProperties_;
    int overlayPlanes_ = 0;
};

}  // namespace marq::gfx::kms
