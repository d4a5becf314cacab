#include "apriltag/apriltag_tracker.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>

#include <algorithm>

#include "marq/base/error.h"
#include "marq/track/pose.h"

namespace marq::track {
namespace {

// libapriltag puts pixel centres at half-integer coordinates; marq (like
// OpenCV) puts them at integers.
constexpr double kApriltagPixelOffset = 0.5;

}  // namespace

AprilTagTracker::AprilTagTracker(const TrackerConfig& config) : config_(config) {
    detector_ = apriltag_detector_create();
    if (detector_ == nullptr) throw Error("libapriltag: cannot create a detector");
    detector_->quad_decimate = config.decimate;
    detector_->nthreads = config.threads;
    detector_->refine_edges = true;
    detector_->decode_sharpening = 0.25;
    for (MarkerFamily family : config.families) {
        apriltag_family_t* table = nullptr;
        switch (family) {
            case MarkerFamily::Tag36h11: table = tag36h11_create(); break;
            case MarkerFamily::Tag36h10: table = tag36h10_create(); break;
            case MarkerFamily::Tag25h9: table = tag25h9_create(); break;
            case MarkerFamily::Tag16h5: table = tag16h5_create(); break;
            case MarkerFamily::ArtkSimple:
            case MarkerFamily::ArtkSimpleThin:
            case MarkerFamily::ArtkBch:
            case MarkerFamily::Template:
                throw Error("the apriltag backend cannot read " + std::string(familyName(family)) +
                            " markers (the marq backend can)");
        }
        apriltag_detector_add_family_bits(detector_, table, config.maxBitErrors);
        families_.emplace_back(family, table);
    }
    detections_.reserve(64);
}

AprilTagTracker::~AprilTagTracker() {
    apriltag_detector_destroy(detector_);
    for (auto& [family, table] : families_) {
        switch (family) {
            case MarkerFamily::Tag36h11: tag36h11_destroy(table); break;
            case MarkerFamily::Tag36h10: tag36h10_destroy(table); break;
            case MarkerFamily::Tag25h9: tag25h9_destroy(table); break;
            case MarkerFamily::Tag16h5: tag16h5_destroy(table); break;
            default: break;
        }
    }
}

std::span<const Detection> AprilTagTracker::detect(const LumaView& view) {
    if (view.pixels == nullptr || view.width <= 0 || view.height <= 0 || view.pixelStep < 1 ||
        view.pixelStep > 4 || view.stride < view.width * view.pixelStep) {
        throw Error("invalid luminance view " + std::to_string(view.width) + "x" +
                    std::to_string(view.height) + " stride " + std::to_string(view.stride) +
                    " pixel step " + std::to_string(view.pixelStep));
    }
    const std::uint8_t* pixels = view.pixels;
    int stride = view.stride;
    if (view.pixelStep != 1) {
        // libapriltag reads only contiguous bytes, so packed luminance (YUYV)
        // is gathered into a scratch plane: a copy the project's own tracker
        // avoids by reading the view in place.
        packed_.resize(static_cast<std::size_t>(view.width) * view.height);
        for (int y = 0; y < view.height; ++y) {
            std::uint8_t* out = &packed_[static_cast<std::size_t>(y) * view.width];
            for (int x = 0; x < view.width; ++x) out[x] = view.at(x, y);
        }
        pixels = packed_.data();
        stride = view.width;
    }
    // libapriltag only reads the image; its struct just lacks the const.
    image_u8_t image{view.width, view.height, stride, const_cast<std::uint8_t*>(pixels)};
    zarray_t* found = apriltag_detector_detect(detector_, &image);

    detections_.clear();
    for (int i = 0; i < zarray_size(found); ++i) {
        apriltag_detection_t* raw = nullptr;
        zarray_get(found, i, &raw);
        Detection d;
        for (const auto& [family, table] : families_) {
            if (table == raw->family) d.family = family;
        }
        d.id = raw->id;
        for (int c = 0; c < 4; ++c) {
            d.corners[c] =
                Vec2{raw->p[c][0] - kApriltagPixelOffset, raw->p[c][1] - kApriltagPixelOffset};
        }
        d.bitErrors = raw->hamming;
        d.decisionMargin = raw->decision_margin;
        if (config_.camera && config_.markerSizeM) {
            const PoseEstimate pose =
                estimateMarkerPose(d.corners, *config_.markerSizeM, *config_.camera);
            if (pose.valid) {
                d.hasPose = true;
                d.markerToCamera = pose.markerToCamera;
                d.reprojectionErrorPx = pose.reprojectionErrorPx;
            }
        }
        detections_.push_back(d);
    }
    apriltag_detections_destroy(found);
    // Deterministic order for consumers and output files.
    std::sort(detections_.begin(), detections_.end(), [](const Detection& a, const Detection& b) {
        return a.family != b.family ? a.family < b.family : a.id < b.id;
    });
    return detections_;
}

}  // namespace marq::track
