#include "kms/kms_device.h"

#include <drm_fourcc.h>
#include <fcntl.h>
#include <unistd.h>
#include <xf86drm.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <utility>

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

PlaneProperties planePropertiesOf(int fd, std::uint32_t planeId) {
    const auto plane = [&](const char* name) {
        return propertyId(fd, planeId, DRM_MODE_OBJECT_PLANE, name);
    };
    return {plane("FB_ID"), plane("CRTC_ID"), plane("SRC_X"),  plane("SRC_Y"),  plane("SRC_W"),
            plane("SRC_H"), plane("CRTC_X"),  plane("CRTC_Y"), plane("CRTC_W"), plane("CRTC_H")};
}

bool complete(const PlaneProperties& p) {
    return p.fbId != 0 && p.crtcId != 0 && p.srcW != 0 && p.srcH != 0 && p.crtcW != 0 &&
           p.crtcH != 0 && p.crtcX != 0 && p.crtcY != 0;
}

}  // namespace

bool Plane::supports(std::uint32_t format) const {
    for (const std::uint32_t f : formats) {
        if (f == format) return true;
    }
    return false;
}

KmsDevice::KmsDevice(const std::string& path, int pictureWidth, int pictureHeight)
    : pictureWidth_(pictureWidth), pictureHeight_(pictureHeight) {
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
    } else {
        // Writeback connectors are listed only to clients that ask; optional.
        drmSetClientCap(fd, DRM_CLIENT_CAP_WRITEBACK_CONNECTORS, 1);
        if (choosePipe(whyNot)) return true;
    }
    ::close(fd);
    fd_ = -1;
    return false;
}

bool KmsDevice::choosePipe(std::string& whyNot) {
    planes_.clear();
    overlayPlanes_ = 0;
    planeId_ = 0;
    writeback_.reset();
    drmModeRes* resources = drmModeGetResources(fd_);
    if (resources == nullptr) {
        whyNot = "not a modesetting device";
        return false;
    }
    int crtcIndex = -1;
    std::uint32_t displayEncoderId = 0;
    for (int c = 0; c < resources->count_connectors && crtcIndex < 0; ++c) {
        drmModeConnector* connector = drmModeGetConnector(fd_, resources->connectors[c]);
        if (connector == nullptr) continue;
        // A writeback connector is no display (found below for read-back).
        if (connector->connector_type != DRM_MODE_CONNECTOR_WRITEBACK &&
            connector->connection == DRM_MODE_CONNECTED && connector->count_modes > 0) {
            // The preferred mode, else the first (drivers list the best first).
            mode_ = connector->modes[0];
            for (int m = 0; m < connector->count_modes; ++m) {
                if ((connector->modes[m].type & DRM_MODE_TYPE_PREFERRED) != 0) {
                    mode_ = connector->modes[m];
                    break;
                }
            }
            modeFitsPicture_ = false;
            if (pictureWidth_ > 0 &&
                (mode_.hdisplay != pictureWidth_ || mode_.vdisplay != pictureHeight_)) {
                // The picture's own size, at the refresh nearest the
                // preferred mode's (vkms lists 640x480 at 85 Hz first).
                const drmModeModeInfo preferred = mode_;
                for (int m = 0; m < connector->count_modes; ++m) {
                    const drmModeModeInfo& candidate = connector->modes[m];
                    if (candidate.hdisplay != pictureWidth_ ||
                        candidate.vdisplay != pictureHeight_ ||
                        (candidate.flags & DRM_MODE_FLAG_INTERLACE) != 0) {
                        continue;
                    }
                    const auto distance = [&](const drmModeModeInfo& mode) {
                        return std::abs(static_cast<int>(mode.vrefresh) -
                                        static_cast<int>(preferred.vrefresh));
                    };
                    if (!modeFitsPicture_ || distance(candidate) < distance(mode_)) {
                        mode_ = candidate;
                        modeFitsPicture_ = true;
                    }
                }
            } else if (pictureWidth_ > 0) {
                modeFitsPicture_ = true;
            }
            for (int e = 0; e < connector->count_encoders && crtcIndex < 0; ++e) {
                drmModeEncoder* encoder = drmModeGetEncoder(fd_, connector->encoders[e]);
                if (encoder == nullptr) continue;
                for (int k = 0; k < resources->count_crtcs; ++k) {
                    if ((encoder->possible_crtcs & (1U << k)) != 0) {
                        crtcIndex = k;
                        displayEncoderId = encoder->encoder_id;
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

    drmModePlaneRes* planeList = drmModeGetPlaneResources(fd_);
    for (std::uint32_t p = 0; planeList != nullptr && p < planeList->count_planes; ++p) {
        drmModePlane* plane = drmModeGetPlane(fd_, planeList->planes[p]);
        if (plane == nullptr) continue;
        if ((plane->possible_crtcs & (1U << crtcIndex)) != 0) {
            Plane info;
            info.id = plane->plane_id;
            propertyId(fd_, plane->plane_id, DRM_MODE_OBJECT_PLANE, "type", &info.type);
            info.formats.assign(plane->formats, plane->formats + plane->count_formats);
            std::uint64_t zpos = 0;
            if (propertyId(fd_, plane->plane_id, DRM_MODE_OBJECT_PLANE, "zpos", &zpos) != 0) {
                info.zpos = zpos;
            }
            info.properties = planePropertiesOf(fd_, info.id);
            if (info.type == DRM_PLANE_TYPE_PRIMARY && planeId_ == 0 &&
                info.supports(DRM_FORMAT_XRGB8888)) {
                planeId_ = info.id;
                planes_.insert(planes_.begin(), std::move(info));
            } else if (info.type != DRM_PLANE_TYPE_PRIMARY && complete(info.properties)) {
                if (info.type == DRM_PLANE_TYPE_OVERLAY) ++overlayPlanes_;
                planes_.push_back(std::move(info));
            }
        }
        drmModeFreePlane(plane);
    }
    if (planeList != nullptr) drmModeFreePlaneResources(planeList);
    if (planeId_ == 0) {
        whyNot = "no primary plane with XRGB8888 for CRTC " + std::to_string(crtcId_);
        return false;
    }
    connectorCrtcProperty_ = propertyId(fd_, connectorId_, DRM_MODE_OBJECT_CONNECTOR, "CRTC_ID");
    crtcModeProperty_ = propertyId(fd_, crtcId_, DRM_MODE_OBJECT_CRTC, "MODE_ID");
    crtcActiveProperty_ = propertyId(fd_, crtcId_, DRM_MODE_OBJECT_CRTC, "ACTIVE");
    planeProperties_ = planes_.front().properties;
    const PlaneProperties& pp = planeProperties_;
    if (connectorCrtcProperty_ == 0 || crtcModeProperty_ == 0 || crtcActiveProperty_ == 0 ||
        pp.fbId == 0 || pp.crtcId == 0 || pp.srcW == 0 || pp.crtcW == 0) {
        whyNot =
            "the driver lacks an atomic property (CRTC_ID, MODE_ID, ACTIVE, FB_ID, SRC_*, CRTC_*)";
        return false;
    }
    findWriteback(crtcIndex, displayEncoderId);
    return true;
}

void KmsDevice::findWriteback(int crtcIndex, std::uint32_t displayEncoderId) {
    drmModeRes* resources = drmModeGetResources(fd_);
    if (resources == nullptr) return;
    // An encoder's bit in possible_clones is its index in the resources.
    const auto encoderBit = [&](std::uint32_t id) {
        for (int e = 0; e < resources->count_encoders; ++e) {
            if (resources->encoders[e] == id) return 1U << e;
        }
        return 0U;
    };
    std::uint32_t displayClones = 0;
    if (drmModeEncoder* display = drmModeGetEncoder(fd_, displayEncoderId)) {
        displayClones = display->possible_clones;
        drmModeFreeEncoder(display);
    }
    for (int c = 0; c < resources->count_connectors && !writeback_; ++c) {
        drmModeConnector* connector = drmModeGetConnector(fd_, resources->connectors[c]);
        if (connector == nullptr) continue;
        bool usable = false;
        bool clones = false;
        if (connector->connector_type == DRM_MODE_CONNECTOR_WRITEBACK) {
            for (int e = 0; e < connector->count_encoders && !usable; ++e) {
                drmModeEncoder* encoder = drmModeGetEncoder(fd_, connector->encoders[e]);
                if (encoder == nullptr) continue;
                usable = (encoder->possible_crtcs & (1U << crtcIndex)) != 0;
                clones = (encoder->possible_clones & encoderBit(displayEncoderId)) != 0 &&
                         (displayClones & encoderBit(encoder->encoder_id)) != 0;
                drmModeFreeEncoder(encoder);
            }
        }
        if (usable) {
            const std::uint32_t id = connector->connector_id;
            const auto property = [&](const char* name) {
                return propertyId(fd_, id, DRM_MODE_OBJECT_CONNECTOR, name);
            };
            Writeback wb{id, property("CRTC_ID"), property("WRITEBACK_FB_ID"),
                         property("WRITEBACK_OUT_FENCE_PTR"), clones};
            if (wb.crtcIdProperty != 0 && wb.fbIdProperty != 0 && wb.outFencePtrProperty != 0) {
                writeback_ = wb;
            }
        }
        drmModeFreeConnector(connector);
    }
    drmModeFreeResources(resources);
}

void addPlane(drmModeAtomicReq* request, const Plane& plane, std::uint32_t crtcId,
              std::uint32_t framebuffer, int x, int y, int width, int height) {
    const PlaneProperties& p = plane.properties;
    const auto add = [&](std::uint32_t property, std::uint64_t value) {
        drmModeAtomicAddProperty(request, plane.id, property, value);
    };
    add(p.fbId, framebuffer);
    add(p.crtcId, crtcId);
    add(p.srcX, 0);
    add(p.srcY, 0);
    add(p.srcW, static_cast<std::uint64_t>(width) << 16);
    add(p.srcH, static_cast<std::uint64_t>(height) << 16);
    add(p.crtcX, static_cast<std::uint64_t>(x));
    add(p.crtcY, static_cast<std::uint64_t>(y));
    add(p.crtcW, static_cast<std::uint64_t>(width));
    add(p.crtcH, static_cast<std::uint64_t>(height));
}

void addModeset(drmModeAtomicReq* request, const KmsDevice& device, std::uint32_t modeBlob) {
    drmModeAtomicAddProperty(request, device.connectorId(), device.connectorCrtcProperty(),
                             device.crtcId());
    drmModeAtomicAddProperty(request, device.crtcId(), device.crtcModeProperty(), modeBlob);
    drmModeAtomicAddProperty(request, device.crtcId(), device.crtcActiveProperty(), 1);
}

}  // namespace marq::gfx::kms
