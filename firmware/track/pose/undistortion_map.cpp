// Building, caching and reading the undistortion table.

#include "marq/track/undistortion_map.h"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

#include "marq/base/error.h"
#include "marq/base/log.h"
#include "pose/undistortion_grid.h"

namespace marq::track {
namespace {

constexpr char kMagic[8] = {'M', 'A', 'R', 'Q', 'U', 'N', 'D', 'T'};

/// The file's header, little-endian on every marq target (aarch64, x86-64).
struct Header {
    char magic[8];
    std::uint32_t version;
    std::uint32_t stepLog2;
    std::uint32_t width, height, cols, rows;
    std::uint64_t key;
    std::uint64_t checksum;  ///< FNV-1a of the node bytes
};
static_assert(sizeof(Header) == 48);

std::uint64_t fnv1a(const void* data, std::size_t size,
                    std::uint64_t hash = 14695981039346656037ULL) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
        hash ^= bytes[i];
        hash *= 1099511628211ULL;
    }
    return hash;
}

void writeAll(int fd, const void* data, std::size_t size, const std::filesystem::path& path) {
    const auto* bytes = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(fd, bytes, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Error::fromErrno("write " + path.string(), errno);
        }
        bytes += n;
        size -= static_cast<std::size_t>(n);
    }
}

}  // namespace

std::uint64_t UndistortionMap::keyOf(const CameraModel& camera) {
    std::uint64_t hash = fnv1a(kMagic, sizeof kMagic);
    const std::int64_t ints[3] = {camera.width, camera.height, kFileVersion};
    hash = fnv1a(ints, sizeof ints, hash);
    const double values[4] = {camera.fx, camera.fy, camera.cx, camera.cy};
    hash = fnv1a(values, sizeof values, hash);
    return fnv1a(camera.distortion.data(), sizeof(double) * camera.distortion.size(), hash);
}

std::filesystem::path UndistortionMap::fileFor(const CameraModel& camera,
                                               const std::filesystem::path& directory) {
    char name[64];
    std::snprintf(name, sizeof name, "undistortion-%016llx.lut",
                  static_cast<unsigned long long>(keyOf(camera)));
    return directory / name;
}

std::filesystem::path UndistortionMap::defaultCacheDirectory() {
    if (const char* systemd = std::getenv("CACHE_DIRECTORY"); systemd && *systemd) {
        // systemd lists several directories separated by ':' when asked to.
        std::string first(systemd);
        return first.substr(0, first.find(':'));
    }
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
        return std::filesystem::path(xdg) / "marq";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::filesystem::path(home) / ".cache" / "marq";
    return "/var/cache/marq";
}

UndistortionMap UndistortionMap::buildWithStep(const CameraModel& camera, int stepLog2) {
    UndistortionMap map;
    map.width_ = camera.width;
    map.height_ = camera.height;
    map.stepLog2_ = stepLog2;
    const int step = 1 << stepLog2;
    // Nodes from one step before pixel 0 to at least one step past the last.
    map.cols_ = (camera.width - 1) / step + 4;
    map.rows_ = (camera.height - 1) / step + 4;
    map.key_ = keyOf(camera);
    map.nodes_.resize(static_cast<std::size_t>(map.cols_) * map.rows_ * 2);
    constexpr double limit = std::numeric_limits<std::int32_t>::max() / 65536.0 - 1;
    for (int j = 0; j < map.rows_; ++j) {
        for (int i = 0; i < map.cols_; ++i) {
            const Vec2 n = camera.pixelToNormalized({(i - 1) * step, (j - 1) * step});
            const Vec2 ideal(camera.fx * n.x() + camera.cx, camera.fy * n.y() + camera.cy);
            std::int32_t* node = &map.nodes_[2 * (static_cast<std::size_t>(j) * map.cols_ + i)];
            for (int k = 0; k < 2; ++k) {
                const double v = std::isfinite(ideal[k]) ? std::clamp(ideal[k], -limit, limit) : 0;
                node[k] = static_cast<std::int32_t>(std::lround(v * 65536));
            }
        }
    }
    return map;
}

double UndistortionMap::worstCentreErrorPx(const CameraModel& camera) const {
    // Bilinear interpolation errs most at the cells' centres.
    const double step = 1 << stepLog2_;
    double worst = 0;
    for (double y = step / 2 - 1; y < height_ + step / 2; y += step) {
        for (double x = step / 2 - 1; x < width_ + step / 2; x += step) {
            const Vec2 n = camera.pixelToNormalized({x, y});
            const Vec2 exact(camera.fx * n.x() + camera.cx, camera.fy * n.y() + camera.cy);
            worst = std::max(worst, (ideal({x, y}) - exact).norm());
        }
    }
    return worst;
}

UndistortionMap UndistortionMap::build(const CameraModel& camera) {
    if (camera.width < 1 || camera.height < 1 || camera.width > 32767 || camera.height > 32767)
        throw Error("undistortion table: camera size " + std::to_string(camera.width) + "x" +
                    std::to_string(camera.height) + " is not 1..32767");
    for (int stepLog2 = 3;; --stepLog2) {
        UndistortionMap map = buildWithStep(camera, stepLog2);
        if (stepLog2 == 0 || map.worstCentreErrorPx(camera) < kMaxErrorPx) return map;
    }
}

UndistortionMap UndistortionMap::cached(const CameraModel& camera,
                                        const std::filesystem::path& directory) {
    const std::filesystem::path file = fileFor(camera, directory);
    const std::uint64_t key = keyOf(camera);
    std::string problem;
    if (std::ifstream in{file, std::ios::binary}) {
        Header h{};
        in.read(reinterpret_cast<char*>(&h), sizeof h);
        const int step = 1 << std::min<std::uint32_t>(h.stepLog2, 3);
        const auto cols = static_cast<std::uint32_t>((camera.width - 1) / step + 4);
        const auto rows = static_cast<std::uint32_t>((camera.height - 1) / step + 4);
        if (!in || std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) {
            problem = "not an undistortion table";
        } else if (h.version != kFileVersion || h.stepLog2 > 3) {
            problem = "version " + std::to_string(h.version) + ", expected " +
                      std::to_string(kFileVersion);
        } else if (h.key != key) {
            problem = "made for another calibration";
        } else if (h.width != static_cast<std::uint32_t>(camera.width) ||
                   h.height != static_cast<std::uint32_t>(camera.height) || h.cols != cols ||
                   h.rows != rows) {
            problem = "made for another image size";
        } else {
            UndistortionMap map;
            map.width_ = camera.width;
            map.height_ = camera.height;
            map.cols_ = static_cast<int>(cols);
            map.rows_ = static_cast<int>(rows);
            map.stepLog2_ = static_cast<int>(h.stepLog2);
            map.key_ = key;
            map.nodes_.resize(static_cast<std::size_t>(cols) * rows * 2);
            const auto bytes =
                static_cast<std::streamsize>(map.nodes_.size() * sizeof(std::int32_t));
            in.read(reinterpret_cast<char*>(map.nodes_.data()), bytes);
            if (in.gcount() != bytes || in.peek() != std::char_traits<char>::eof()) {
                problem = "wrong length";
            } else if (fnv1a(map.nodes_.data(), static_cast<std::size_t>(bytes)) != h.checksum) {
                problem = "checksum mismatch";
            } else {
                map.loaded_ = true;
                return map;
            }
        }
        MARQ_LOG(Warning) << file.string() << ": " << problem
                          << "; rebuilding the undistortion table";
    }
    UndistortionMap map = build(camera);
    // Written next to its final name and renamed: a reader never sees half a file.
    const std::filesystem::path temporary = file.string() + ".tmp." + std::to_string(::getpid());
    try {
        std::filesystem::create_directories(directory);
        const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0) throw Error::fromErrno("open " + temporary.string(), errno);
        Header h{};
        std::memcpy(h.magic, kMagic, sizeof kMagic);
        h.version = kFileVersion;
        h.stepLog2 = static_cast<std::uint32_t>(map.stepLog2_);
        h.width = static_cast<std::uint32_t>(map.width_);
        h.height = static_cast<std::uint32_t>(map.height_);
        h.cols = static_cast<std::uint32_t>(map.cols_);
        h.rows = static_cast<std::uint32_t>(map.rows_);
        h.key = key;
        const std::size_t bytes = map.nodes_.size() * sizeof(std::int32_t);
        h.checksum = fnv1a(map.nodes_.data(), bytes);
        try {
            writeAll(fd, &h, sizeof h, temporary);
            writeAll(fd, map.nodes_.data(), bytes, temporary);
            if (::fsync(fd) != 0) throw Error::fromErrno("fsync " + temporary.string(), errno);
        } catch (...) {
            ::close(fd);
            throw;
        }
        ::close(fd);
        std::filesystem::rename(temporary, file);
        if (const int dir = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
            dir >= 0) {
            ::fsync(dir);
            ::close(dir);
        }
        MARQ_LOG(Info) << "wrote undistortion table " << file.string();
    } catch (const std::exception& e) {
        std::error_code ignored;
        std::filesystem::remove(temporary, ignored);
        MARQ_LOG(Warning) << "cannot cache the undistortion table in " << directory.string() << ": "
                          << e.what();
    }
    return map;
}

void UndistortionMap::idealQ16(std::int32_t xQ8, std::int32_t yQ8, std::int64_t& x,
                               std::int64_t& y) const {
    const fixed::UndistortionGrid grid{stepLog2_, cols_, rows_, nodes_.data()};
    fixed::idealQ16(grid, xQ8, yQ8, x, y);
}

Vec2 UndistortionMap::ideal(const Vec2& distorted) const {
    std::int64_t x = 0, y = 0;
    idealQ16(static_cast<std::int32_t>(std::lround(distorted.x() * 256)),
             static_cast<std::int32_t>(std::lround(distorted.y() * 256)), x, y);
    return {std::ldexp(static_cast<double>(x), -16), std::ldexp(static_cast<double>(y), -16)};
}

}  // namespace marq::track
