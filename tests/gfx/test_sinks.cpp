#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "marq/gfx/frame_sink.h"
#include "support/alloc_counter.h"

namespace marq::gfx {
namespace {

namespace fs = std::filesystem;

constexpr Xrgb kWhite = rgb(255, 255, 255);
constexpr Xrgb kBlack = rgb(0, 0, 0);
constexpr Xrgb kRed = rgb(255, 0, 0);

class TempDir {
public:
    TempDir() {
        static std::atomic<int> counter{0};
        path_ = fs::temp_directory_path() /
                ("marq_test_gfx_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

/// A picture whose rows are further apart than its width, as a scanout buffer's.
struct Picture {
    Picture(int w, int h, int extra = 3)
        : pixels(static_cast<std::size_t>(w + extra) * h, 0x00ABCDEF),
          view{pixels.data(), w, h, w + extra} {}
    std::vector<Xrgb> pixels;
    FramebufferView view;
};

std::string readFile(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Y4mFrame {
    std::vector<std::uint8_t> y, u, v;
};

struct Y4mFile {
    int width = 0, height = 0;
    std::vector<std::string> tags;
    std::vector<Y4mFrame> frames;
};

/// Parses a 4:2:0 YUV4MPEG2 file by hand so the test does not trust the
/// capture room's reader.
Y4mFile parseY4m(const std::string& bytes) {
    Y4mFile out;
    const std::size_t headerEnd = bytes.find('\n');
    if (headerEnd == std::string::npos) throw std::runtime_error("no header line");
    std::istringstream header(bytes.substr(0, headerEnd));
    std::string token;
    header >> token;
    if (token != "YUV4MPEG2") throw std::runtime_error("bad magic " + token);
    while (header >> token) {
        out.tags.push_back(token);
        if (token[0] == 'W') out.width = std::stoi(token.substr(1));
        if (token[0] == 'H') out.height = std::stoi(token.substr(1));
    }
    const std::size_t lumaSize = static_cast<std::size_t>(out.width) * out.height;
    const std::size_t chromaSize =
        static_cast<std::size_t>((out.width + 1) / 2) * ((out.height + 1) / 2);
    std::size_t pos = headerEnd + 1;
    while (pos < bytes.size()) {
        const std::size_t lineEnd = bytes.find('\n', pos);
        if (lineEnd == std::string::npos || bytes.compare(pos, 5, "FRAME") != 0) {
            throw std::runtime_error("bad frame header at " + std::to_string(pos));
        }
        pos = lineEnd + 1;
        if (bytes.size() - pos < lumaSize + 2 * chromaSize) throw std::runtime_error("short frame");
        const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data()) + pos;
        Y4mFrame f;
        f.y.assign(p, p + lumaSize);
        f.u.assign(p + lumaSize, p + lumaSize + chromaSize);
        f.v.assign(p + lumaSize + chromaSize, p + lumaSize + 2 * chromaSize);
        out.frames.push_back(std::move(f));
        pos += lumaSize + 2 * chromaSize;
    }
    return out;
}

// Floating-point BT.601 full range, the reference for the fixed-point code.
struct Yuv {
    double y, u, v;
};
Yuv referenceYuv(Xrgb p) {
    const double r = (p >> 16) & 0xFF;
    const double g = (p >> 8) & 0xFF;
    const double b = p & 0xFF;
    return {0.299 * r + 0.587 * g + 0.114 * b, 128 - 0.168736 * r - 0.331264 * g + 0.5 * b,
            128 + 0.5 * r - 0.418688 * g - 0.081312 * b};
}
double clamp255(double v) { return std::clamp(std::round(v), 0.0, 255.0); }

void expectMatchesReference(const FramebufferView& pic, const Y4mFrame& f) {
    const int cw = (pic.width + 1) / 2;
    for (int y = 0; y < pic.height; ++y) {
        for (int x = 0; x < pic.width; ++x) {
            EXPECT_NEAR(f.y[static_cast<std::size_t>(y) * pic.width + x],
                        clamp255(referenceYuv(pic.at(x, y)).y), 1)
                << "Y at " << x << "," << y;
        }
    }
    for (int cy = 0; cy < (pic.height + 1) / 2; ++cy) {
        for (int cx = 0; cx < cw; ++cx) {
            double u = 0, v = 0;
            int n = 0;
            for (int y = 2 * cy; y < std::min(2 * cy + 2, pic.height); ++y) {
                for (int x = 2 * cx; x < std::min(2 * cx + 2, pic.width); ++x) {
                    const Yuv c = referenceYuv(pic.at(x, y));
                    u += c.u;
                    v += c.v;
                    ++n;
                }
            }
            const auto i = static_cast<std::size_t>(cy) * cw + cx;
            EXPECT_NEAR(f.u[i], clamp255(u / n), 1) << "U at block " << cx << "," << cy;
            EXPECT_NEAR(f.v[i], clamp255(v / n), 1) << "V at block " << cx << "," << cy;
        }
    }
}

void fillBlock(const FramebufferView& pic, int bx, int by, Xrgb a, Xrgb b, Xrgb c, Xrgb d) {
    pic.at(2 * bx, 2 * by) = a;
    pic.at(2 * bx + 1, 2 * by) = b;
    pic.at(2 * bx, 2 * by + 1) = c;
    pic.at(2 * bx + 1, 2 * by + 1) = d;
}

// ---- Y4M -----------------------------------------------------------------------

TEST(Y4mSink, WritesBt601FullRangeI420) {
    TempDir dir;
    const fs::path file = dir.path() / "out.y4m";
    auto sink = createFrameSink(file, 8, 4, 30, 1);

    Picture first(8, 4);
    const FramebufferView& p = first.view;
    fillBlock(p, 0, 0, kWhite, kWhite, kWhite, kWhite);
    fillBlock(p, 1, 0, kBlack, kBlack, kBlack, kBlack);
    fillBlock(p, 2, 0, kRed, kRed, kRed, kRed);
    fillBlock(p, 3, 0, kRed, kBlack, kBlack, kBlack);  // chroma averages 1 red + 3 black
    fillBlock(p, 0, 1, kWhite, kBlack, kBlack, kWhite);
    fillBlock(p, 1, 1, kRed, kRed, kRed, kRed);
    fillBlock(p, 2, 1, rgb(0, 255, 0), rgb(0, 0, 255), rgb(10, 200, 30), rgb(128, 128, 128));
    fillBlock(p, 3, 1, kBlack, kBlack, kBlack, kBlack);
    Picture second(8, 4);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 8; ++x) second.view.at(x, y) = x < 2 ? kWhite : kRed;
    }
    sink->write(first.view);
    sink->write(second.view);
    sink->close();

    const Y4mFile y4m = parseY4m(readFile(file));
    EXPECT_EQ(y4m.width, 8);
    EXPECT_EQ(y4m.height, 4);
    EXPECT_NE(std::find(y4m.tags.begin(), y4m.tags.end(), "F30:1"), y4m.tags.end());
    const bool c420 = std::any_of(y4m.tags.begin(), y4m.tags.end(),
                                  [](const std::string& t) { return t.rfind("C420", 0) == 0; });
    EXPECT_TRUE(c420);
    ASSERT_EQ(y4m.frames.size(), 2u);
    const Y4mFrame& f = y4m.frames[0];

    // The values the spec names, from the first row of blocks.
    EXPECT_EQ(f.y[0], 255);  // white
    EXPECT_EQ(f.u[0], 128);
    EXPECT_EQ(f.v[0], 128);
    EXPECT_EQ(f.y[2], 0);  // black
    EXPECT_EQ(f.u[1], 128);
    EXPECT_EQ(f.v[1], 128);
    EXPECT_NEAR(f.y[4], 76, 1);  // red
    EXPECT_NEAR(f.u[2], 85, 1);
    EXPECT_NEAR(f.v[2], 255, 1);
    // Chroma of a mixed block is the average of its four pixels.
    EXPECT_NEAR(f.y[6], 76, 1);
    EXPECT_EQ(f.y[7], 0);
    EXPECT_NEAR(f.u[3], 128 - 43.03 / 4, 1);
    EXPECT_NEAR(f.v[3], 128 + 127.5 / 4, 1);
    // White/black checkerboard: neutral chroma.
    EXPECT_EQ(f.u[4], 128);
    EXPECT_EQ(f.v[4], 128);
    expectMatchesReference(first.view, y4m.frames[0]);
    expectMatchesReference(second.view, y4m.frames[1]);
    EXPECT_FALSE(fs::exists(dir.path() / "out.y4m.partial"));
}

TEST(Y4mSink, OddSizeAveragesTheEdgePixelsThatExist) {
    TempDir dir;
    const fs::path file = dir.path() / "odd.y4m";
    auto sink = createFrameSink(file, 5, 3, 25, 1);
    Picture pic(5, 3);
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 5; ++x) pic.view.at(x, y) = x == 4 ? kRed : (y == 2 ? kWhite : kBlack);
    }
    sink->write(pic.view);
    sink->close();
    const Y4mFile y4m = parseY4m(readFile(file));
    ASSERT_EQ(y4m.frames.size(), 1u);
    const Y4mFrame& f = y4m.frames[0];
    ASSERT_EQ(f.u.size(), 6u);    // 3 x 2
    EXPECT_NEAR(f.v[2], 255, 1);  // column 4 alone: pure red
    EXPECT_NEAR(f.u[2], 85, 1);
    EXPECT_NEAR(f.v[5], 255, 1);  // bottom-right corner pixel alone
    EXPECT_EQ(f.u[3], 128);       // white row alone
    EXPECT_EQ(f.y[2 * 5], 255);
    expectMatchesReference(pic.view, f);
}

TEST(Y4mSink, SizeMismatchIsAnError) {
    TempDir dir;
    auto sink = createFrameSink(dir.path() / "a.y4m", 8, 4, 30, 1);
    Picture pic(4, 4);
    try {
        sink->write(pic.view);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("4x4"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("8x4"), std::string::npos) << e.what();
    }
}

TEST(Y4mSink, WritesDoNotAllocate) {
    TempDir dir;
    auto sink = createFrameSink(dir.path() / "alloc.y4m", 64, 48, 30, 1);
    Picture pic(64, 48, 16);
    for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 64; ++x) pic.view.at(x, y) = rgb(x * 4, y * 5, (x + y) * 2);
    }
    sink->write(pic.view);
    test::startCountingAllocations();
    for (int i = 0; i < 10; ++i) sink->write(pic.view);
    const long allocations = test::stopCountingAllocations();
    EXPECT_EQ(allocations, 0);
    sink->close();
    EXPECT_EQ(parseY4m(readFile(dir.path() / "alloc.y4m")).frames.size(), 11u);
}

// ---- PNG -----------------------------------------------------------------------

std::vector<std::uint8_t> readPngRgb(const fs::path& file, int& width, int& height) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    if (png_image_begin_read_from_file(&image, file.c_str()) == 0) {
        throw std::runtime_error(file.string() + ": " + image.message);
    }
    // 8-bit RGB without alpha, as written.
    EXPECT_EQ(image.format, static_cast<png_uint_32>(PNG_FORMAT_RGB));
    image.format = PNG_FORMAT_RGB;
    std::vector<std::uint8_t> rgb(PNG_IMAGE_SIZE(image));
    if (png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr) == 0) {
        throw std::runtime_error(file.string() + ": " + image.message);
    }
    width = static_cast<int>(image.width);
    height = static_cast<int>(image.height);
    return rgb;
}

TEST(PngSink, WritesNumberedRgbFramesExactly) {
    TempDir dir;
    const fs::path target = dir.path() / "frames" / "nested";
    auto sink = createFrameSink(target, 7, 5, 30, 1);
    ASSERT_TRUE(fs::is_directory(target));
    std::vector<Picture> pictures;
    for (int k = 0; k < 2; ++k) {
        Picture& pic = pictures.emplace_back(7, 5, 4);
        for (int y = 0; y < 5; ++y) {
            for (int x = 0; x < 7; ++x) {
                pic.view.at(x, y) =
                    rgb(static_cast<std::uint8_t>(x * 37 + k), static_cast<std::uint8_t>(y * 51),
                        static_cast<std::uint8_t>(x * y * 7 + k * 100));
            }
        }
        sink->write(pic.view);
    }
    sink->close();

    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(target)) {
        names.insert(entry.path().filename().string());
    }
    EXPECT_EQ(names, (std::set<std::string>{"frame_000000.png", "frame_000001.png"}));
    for (int k = 0; k < 2; ++k) {
        int w = 0, h = 0;
        const auto rgb = readPngRgb(target / ("frame_00000" + std::to_string(k) + ".png"), w, h);
        ASSERT_EQ(w, 7);
        ASSERT_EQ(h, 5);
        const FramebufferView& pic = pictures[static_cast<std::size_t>(k)].view;
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3;
                const Xrgb got = gfx::rgb(rgb[i], rgb[i + 1], rgb[i + 2]);
                ASSERT_EQ(got, pic.at(x, y)) << "frame " << k << " at " << x << "," << y;
            }
        }
    }
}

TEST(PngSink, TargetThatIsAFileIsAnError) {
    TempDir dir;
    const fs::path file = dir.path() / "not_a_dir";
    std::ofstream(file) << "x";
    try {
        createFrameSink(file, 4, 4, 30, 1);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("not_a_dir"), std::string::npos) << e.what();
    }
}

TEST(FrameSink, RejectsBadSize) {
    TempDir dir;
    EXPECT_THROW(createFrameSink(dir.path() / "x.y4m", 0, 4, 30, 1), Error);
    EXPECT_THROW(createFrameSink(dir.path() / "pngs", 4, -1, 30, 1), Error);
}

}  // namespace
}  // namespace marq::gfx
