#include "kms/kms_device.h"

#include <drm_fourcc.h>
#include <fcntl.h>
#include <unistd.h>
#include <xf86drm.h>

#include <cerrno>
#include <cstring>
#include <string_view>

#include "marq/base/error.h"

namespace marq::gfx::kms {
namespace {

// Property id by name on one KMS object, 0 if absent.
std::uint32_t propertyId(int fd, std::uint32_t object, std::uint32_t type, std::string_view name,
                         std::uint64_t* value = nullptr) {
    drmModeObjectProperties* props = drmModeObjectGetProperties(fd, object, type);
    if (props == nullptr) return 0;
    std::uint32_t id = 0;
    for (std::uint32_t i = 0; i < props->count_props && id == 0; ++i) {
        drmModePropertyRes* prop = drmModeGetProperty(fd, props->props[i]);
        if (prop == nullptr) continue;
        if (name == prop->name) {
            id = prop->prop_id;
            if (value != nullptr) *value = props->prop_values[i];
        }
        drmModeFreeProperty(prop);
    }
    drmModeFreeObjectProperties(props);
    return id;
}

bool supportsFormat(const drmModePlane& plane, std::uint32_t format) {
    for (std::uint32_t i = 0; i < plane.count_formats; ++i) {
        if (plane.formats[i] == format) return true;
    }
    return false;
}

}  // namespace

KmsDevice::KmsDevice(const std::string& path) {
    std::string reasons;
    if (!path.empty()) {
        std::string whyNot;
        if (!open(path, whyNot)) throw Error("kms: " + path + ": " + whyNot);
        return;
    }
    for (int i = 0; i < 16; ++i) {
        const std::string candidate = "/dev/dri/card" + std::to_string(i);
        if (::access(candidate.c_str(), F_OK) != 0) continue;
        std::string whyNot;
        if (open(candidate, whyNot)) return;
        reasons += "; " + candidate + ": " + whyNot;
    }
    throw Error("kms: no DRM device with a connected display" +
                (reasons.empty() ? std::string(" (no /dev/dri/card*)") : reasons));
}

KmsDevice::~KmsDevice() {
    if (fd_ >= 0) ::close(fd_);
}

double KmsDevice::framePeriodNs() const {
    if (mode_.clock == 0) return 0;
    return 1e6 * mode_.htotal * mode_.vtotal / mode_.clock;  // clock in kHz
}

bool KmsDevice::open(const std::string& path, std::string& whyNot) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
        whyNot = std::strerror(errno);
        return false;
    }
    fd_ = fd;
    path_ = path;
    if (drmVersion* version = drmGetVersion(fd)) {
        driver_ = version->name;
        drmFreeVersion(version);
    }
    std::uint64_t dumb = 0;
    if (drmGetCap(fd, DRM_CAP_DUMB_BUFFER, &dumb) != 0 || dumb == 0) {
        whyNot = "no dumb buffers";
    } else if (drmSetClientCap(fd, DRM_CLIENT_CAP_UNIVERSAL_PLANES, 1) != 0 ||
               drmSetClientCap(fd, DRM_CLIENT_CAP_ATOMIC, 1) != 0) {
        whyNot = "no atomic modesetting (driver " + driver_ + ")";
    } else if (choosePipe(whyNot)) {
        return true;
    }
    ::close(fd);
    fd_ = -1;
    return false;
}

bool KmsDevice::choosePipe(std::string& whyNot) {
    drmModeRes* resources = drmModeGetResources(fd_);
    if (resources == nullptr) {
        whyNot = "not a modesetting device";
        return false;
    }
    int crtcIndex = -1;
    for (int c = 0; c < resources->count_connectors && crtcIndex < 0; ++c) {
        drmModeConnector* connector = drmModeGetConnector(fd_, resources->connectors[c]);
        if (connector == nullptr) continue;
        if (connector->connection == DRM_MODE_CONNECTED && connector->count_modes > 0) {
            // The preferred mode, else the first (drivers list the best first).
            mode_ = connector->modes[0];
            for (int m = 0; m < connector->count_modes; ++m) {
                if ((connector->modes[m].type & DRM_MODE_TYPE_PREFERRED) != 0) {
                    mode_ = connector->modes[m];
                    break;
                }
            }
            for (int e = 0; e < connector->count_encoders && crtcIndex < 0; ++e) {
                drmModeEncoder* encoder = drmModeGetEncoder(fd_, connector->encoders[e]);
                if (encoder == nullptr) continue;
                for (int k = 0; k < resources->count_crtcs; ++k) {
                    if ((encoder->possible_crtcs & (1U << k)) != 0) {
                        crtcIndex = k;
                        break;
                    }
                }
                drmModeFreeEncoder(encoder);
            }
            if (crtcIndex >= 0) {
                connectorId_ = connector->connector_id;
                const char* type = drmModeGetConnectorTypeName(connector->connector_type);
                connectorName_ = std::string(type != nullptr ? type : "?") + "-" +
                                 std::to_string(connector->connector_type_id);
            }
        }
        drmModeFreeConnector(connector);
    }
    if (crtcIndex < 0) {
        drmModeFreeResources(resources);
        whyNot = "no connected connector with a mode and a CRTC";
        return false;
    }
    crtcId_ = resources->crtcs[crtcIndex];
    drmModeFreeResources(resources);

    drmModePlaneRes* planes = drmModeGetPlaneResources(fd_);
    for (std::uint32_t p = 0; planes != nullptr && p < planes->count_planes; ++p) {
        drmModePlane* plane = drmModeGetPlane(fd_, planes->planes[p]);
        if (plane == nullptr) continue;
        if ((plane->possible_crtcs & (1U << crtcIndex)) != 0) {
            std::uint64_t type = 0;
            propertyId(fd_, plane->plane_id, DRM_MODE_OBJECT_PLANE, "type", &type);
            if (type == DRM_PLANE_TYPE_PRIMARY && planeId_ == 0 &&
                supportsFormat(*plane, DRM_FORMAT_XRGB8888)) {
                planeId_ = plane->plane_id;
            } else if (type == DRM_PLANE_TYPE_OVERLAY) {
                ++overlayPlanes_;
            }
        }
        drmModeFreePlane(plane);
    }
    if (planes != nullptr) drmModeFreePlaneResources(planes);
    if (planeId_ == 0) {
        whyNot = "no primary plane with XRGB8888 for CRTC " + std::to_string(crtcId_);
        return false;
    }
    connectorCrtcProperty_ = propertyId(fd_, connectorId_, DRM_MODE_OBJECT_CONNECTOR, "CRTC_ID");
    crtcModeProperty_ = propertyId(fd_, crtcId_, DRM_MODE_OBJECT_CRTC, "MODE_ID");
    crtcActiveProperty_ = propertyId(fd_, crtcId_, DRM_MODE_OBJECT_CRTC, "ACTIVE");
    PlaneProperties& pp = planeProperties_;
    const auto plane = [&](const char* name) {
        return propertyId(fd_, planeId_, DRM_MODE_OBJECT_PLANE, name);
    };
    pp = {plane("FB_ID"), plane("CRTC_ID"), plane("SRC_X"),  plane("SRC_Y"),  plane("SRC_W"),
          plane("SRC_H"), plane("CRTC_X"),  plane("CRTC_Y"), plane("CRTC_W"), plane("CRTC_H")};
    if (connectorCrtcProperty_ == 0 || crtcModeProperty_ == 0 || crtcActiveProperty_ == 0 ||
        pp.fbId == 0 || pp.crtcId == 0 || pp.srcW == 0 || pp.crtcW == 0) {
        whyNot =
            "the driver lacks an atomic property (CRTC_ID, MODE_ID, ACTIVE, FB_ID, SRC_*, CRTC_*)";
        return false;
    }
    return true;
}

}  // namespace marq::gfx::kms
