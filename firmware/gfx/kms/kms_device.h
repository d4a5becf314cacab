#pragma once
/// \file
/// One DRM device opened for atomic modesetting: the first connected
/// connector, the mode of the picture's size where it offers one (else its
/// preferred mode), a CRTC that can drive it, that CRTC's
/// primary plane and every other plane it can use (with their formats and
/// zpos), a writeback connector where the driver has one, with every
/// property id resolved once (as kmscube does).

#include <xf86drmMode.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace marq::gfx::kms {

struct PlaneProperties {
    std::uint32_t fbId = 0, crtcId = 0, srcX = 0, srcY = 0, srcW = 0, srcH = 0, crtcX = 0,
                  crtcY = 0, crtcW = 0, crtcH = 0;
};

/// A plane the chosen CRTC can use.
struct Plane {
    std::uint32_t id = 0;
    std::uint64_t type = 0;  ///< DRM_PLANE_TYPE_PRIMARY, _OVERLAY, _CURSOR
    std::vector<std::uint32_t> formats;
    PlaneProperties properties;
    std::optional<std::uint64_t> zpos;  ///< absent: the driver has no zpos property

    bool supports(std::uint32_t format) const;
};

/// A writeback connector (the CRTC's composed picture written into a
/// framebuffer, e.g. vkms with enable_writeback=1).
struct Writeback {
    std::uint32_t connectorId = 0;
    std::uint32_t crtcIdProperty = 0, fbIdProperty = 0, outFencePtrProperty = 0;
    /// Whether the writeback encoder and the display's encoder may drive the
    /// CRTC together (each lists the other in possible_clones). The atomic
    /// check refuses two encoders on a CRTC otherwise (Linux 6.1.194's
    /// drm_atomic_check_valid_clones, drm_atomic_helper.c), so without it the
    /// display's connector leaves the CRTC while the writeback runs.
    bool clonesDisplay = false;
};

class KmsDevice {
public:
    /// `path` empty: the first /dev/dri/cardN with a connected display.
    /// `pictureWidth` x `pictureHeight` (0: none): a mode of exactly that
    /// size is taken when the connector offers one (the one whose refresh is
    /// nearest the preferred mode's), so the picture fills the display and a
    /// capture buffer of that size can be its primary plane; else the
    /// preferred mode. Throws marq::Error saying what is missing (no device,
    /// no atomic support, no connected connector, no usable plane).
    explicit KmsDevice(const std::string& path, int pictureWidth = 0, int pictureHeight = 0);
    ~KmsDevice();
    KmsDevice(const KmsDevice&) = delete;
    KmsDevice& operator=(const KmsDevice&) = delete;

    int fd() const { return fd_; }
    const std::string& path() const { return path_; }
    const std::string& driver() const { return driver_; }
    const std::string& connectorName() const { return connectorName_; }
    const drmModeModeInfo& mode() const { return mode_; }
    /// Whether mode() has the picture's size.
    bool modeFitsPicture() const { return modeFitsPicture_; }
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
    /// Every plane the CRTC can use, the primary first.
    const std::vector<Plane>& planes() const { return planes_; }
    /// The CRTC's writeback connector, if the driver offers one.
    const std::optional<Writeback>& writeback() const { return writeback_; }

private:
    bool open(const std::string& path, std::string& whyNot);
    bool choosePipe(std::string& whyNot);
    void findWriteback(int crtcIndex, std::uint32_t displayEncoderId);

    int fd_ = -1;
    std::string path_, driver_, connectorName_;
    drmModeModeInfo mode_{};
    int pictureWidth_ = 0, pictureHeight_ = 0;
    bool modeFitsPicture_ = false;
    std::uint32_t connectorId_ = 0, crtcId_ = 0, planeId_ = 0;
    std::uint32_t connectorCrtcProperty_ = 0, crtcModeProperty_ = 0, crtcActiveProperty_ = 0;
    PlaneProperties planeProperties_;
    int overlayPlanes_ = 0;
    std::vector<Plane> planes_;
    std::optional<Writeback> writeback_;
};

/// Adds to an atomic request: `plane` scans out `framebuffer` 1:1 at (x, y)
/// of the CRTC, width x height.
void addPlane(drmModeAtomicReq* request, const Plane& plane, std::uint32_t crtcId,
              std::uint32_t framebuffer, int x, int y, int width, int height);
/// Adds the modeset of a first commit: the connector on the CRTC, the mode
/// (a property blob of device.mode()), active. Needs ALLOW_MODESET.
void addModeset(drmModeAtomicReq* request, const KmsDevice& device, std::uint32_t modeBlob);

}  // namespace marq::gfx::kms
