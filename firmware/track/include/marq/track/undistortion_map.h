#pragma once
/// \file
/// Lens undistortion of refined corners through a lookup table: the ideal
/// (undistorted) pixel of every distorted position, from a grid of ideal
/// positions (Q16 fixed point) interpolated bilinearly in integers. The grid
/// step (8, 4, 2 or 1 px) is the coarsest whose interpolation error at the
/// cell centres stays below kMaxErrorPx. Built once per calibration and image size with the
/// camera's iterative undistortion, and cached on disk so a restart only reads it.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "marq/base/camera_model.h"
#include "marq/base/geometry.h"
#include "marq/track/pose.h"

namespace marq::track {

class UndistortionMap {
public:
    static constexpr double kMaxErrorPx = 0.004;
    static constexpr std::uint32_t kFileVersion = 1;

    /// Builds the table for `camera` at its width x height (ideal pixels by
    /// CameraModel::pixelToNormalized).
    static UndistortionMap build(const CameraModel& camera);

    /// The table from `directory`/undistortion-KEY.lut if that file is valid
    /// (magic, version, key, size, checksum); otherwise builds it, logs why,
    /// and writes the file atomically (temporary file, fsync, rename). A
    /// directory that cannot be written costs only the log line.
    static UndistortionMap cached(const CameraModel& camera,
                                  const std::filesystem::path& directory);

    /// $CACHE_DIRECTORY (systemd's CacheDirectory=, /var/cache/marq for
    /// marqd), else $XDG_CACHE_HOME/marq, else $HOME/.cache/marq, else
    /// /var/cache/marq.
    static std::filesystem::path defaultCacheDirectory();

    /// Hash of everything the table depends on: intrinsics, distortion,
    /// image size and file version.
    static std::uint64_t keyOf(const CameraModel& camera);

    /// The cache file for `camera` in `directory`.
    static std::filesystem::path fileFor(const CameraModel& camera,
                                         const std::filesystem::path& directory);

    /// Ideal pixel of a distorted one, pixel convention of geometry.h.
    Vec2 ideal(const Vec2& distorted) const;
    /// The same in fixed point (integer only): Q8 in, Q16 out.
    void idealQ16(std::int32_t xQ8, std::int32_t yQ8, std::int64_t& x, std::int64_t& y) const;

    int width() const { return width_; }
    int stepPx() const { return 1 << stepLog2_; }
    int height() const { return height_; }
    std::uint64_t key() const { return key_; }
    /// Whether cached() read the table from its file (false: built).
    bool loadedFromCache() const { return loaded_; }

private:
    static UndistortionMap buildWithStep(const CameraModel& camera, int stepLog2);
    double worstCentreErrorPx(const CameraModel& camera) const;

    int width_ = 0, height_ = 0, cols_ = 0, rows_ = 0, stepLog2_ = 0;
    std::uint64_t key_ = 0;
    bool loaded_ = false;
    std::vector<std::int32_t> nodes_;  ///< rows x cols x (x, y), Q16 px
};

/// estimateSquarePose (pose.h) with the corners undistorted through the
/// table instead of the calibration's iterative inverse.
PoseEstimate estimateSquarePose(const Quad& corners, double markerSizeM, const CameraModel& camera,
                                PoseArithmetic arithmetic, const UndistortionMap& undistortion,
                                PoseEstimate* alternative = nullptr);

}  // namespace marq::track
