// marq and marqd as their users run them: on the built-in demo video, on
// bad input, and under a service manager.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <png.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "marq/capture/y4m_source.h"
#include "support/ground_truth.h"
#include "support/run_program.h"

namespace {

using marq::testing::generated;
using marq::testing::runProgram;
using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kMarq = MARQ_BINARY;
const std::string kMarqd = MARQD_BINARY;

std::filesystem::path scratchDir(const std::string& name) {
    const auto dir = std::filesystem::path(::testing::TempDir()) / ("programs_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

std::vector<nlohmann::json> jsonLines(const std::string& text) {
    std::vector<nlohmann::json> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
    return lines;
}

// A chroma sample of the composited output (4:2:0, BT.601 full range).
struct Yuv {
    int y, u, v;
};
Yuv yuvAt(const marq::capture::Frame& frame, int x, int y) {
    return {frame.planes[0].data[y * frame.planes[0].stride + x],
            frame.planes[1].data[(y / 2) * frame.planes[1].stride + x / 2],
            frame.planes[2].data[(y / 2) * frame.planes[2].stride + x / 2]};
}

TEST(MarqReplay, DemoVideoIsTrackedAndCompositedWhereTheGroundTruthSays) {
    const auto dir = scratchDir("demo");
    const auto demoDir = generated("demo");
    const auto result = runProgram(
        {kMarq, "replay", "--out", (dir / "composited.y4m").string(), "--stats",
         (dir / "stats.json").string(), "--detections", (dir / "detections.jsonl").string()},
        {{"MARQ_DEMO_DIR", demoDir.string()}});
    ASSERT_EQ(result.exitCode, 0) << result.err;
    EXPECT_THAT(result.out, HasSubstr("p50 ms"));
    EXPECT_THAT(result.err, HasSubstr("replaying the demo video"));

    const auto truth = marq::testing::loadGroundTruth(demoDir / "demo-v1.json");
    const auto detections = jsonLines(marq::testing::slurp((dir / "detections.jsonl").string()));
    ASSERT_EQ(detections.size(), truth.frames.size());

    marq::capture::Y4mSource composited(dir / "composited.y4m");
    ASSERT_EQ(composited.info().frameCount, static_cast<std::int64_t>(truth.frames.size()));
    ASSERT_EQ(composited.info().format, marq::capture::PixelFormat::Yuv420);

    int visible = 0, matched = 0, cornersChecked = 0, cornersMarked = 0;
    double worstCorner = 0;
    marq::capture::FrameRef out;
    for (std::size_t f = 0; f < truth.frames.size(); ++f) {
        ASSERT_TRUE(nextFrame(composited, out));
        for (const auto& m : truth.frames[f].markers) {
            if (!m.fullyVisible) continue;
            ++visible;
            for (const auto& d : detections[f]["markers"]) {
                if (d["id"] != m.id) continue;
                ++matched;
                for (int c = 0; c < 4; ++c) {
                    const double dx = d["corners"][c][0].get<double>() - m.corners[c][0];
                    const double dy = d["corners"][c][1].get<double>() - m.corners[c][1];
                    worstCorner = std::max(worstCorner, std::hypot(dx, dy));
                    // The overlay puts a red (corner 0: magenta) dot on each
                    // corner: strong red-difference chroma in the output.
                    const Yuv p = yuvAt(*out, static_cast<int>(std::lround(m.corners[c][0])),
                                        static_cast<int>(std::lround(m.corners[c][1])));
                    ++cornersChecked;
                    if (p.v > 200 && p.y < 140) ++cornersMarked;
                }
            }
        }
    }
    ASSERT_GT(visible, 300) << "the demo should show several markers in most frames";
    EXPECT_EQ(matched, visible) << "every fully visible marker must be found";
    EXPECT_LT(worstCorner, 1.5);
    // Corners of one marker can fall on another marker's outline; nearly all
    // must still show the dot.
    EXPECT_GE(cornersMarked, cornersChecked * 98 / 100) << cornersMarked << "/" << cornersChecked;

    std::ifstream statsFile(dir / "stats.json");
    const auto stats = nlohmann::json::parse(statsFile);
    EXPECT_EQ(stats["frames"], truth.frames.size());
    EXPECT_GT(stats["fps"].get<double>(), 0);
    for (const char* stage : {"video", "tracking", "render", "overlay", "present", "frame"}) {
        ASSERT_TRUE(stats["stages"].contains(stage)) << stage;
        EXPECT_GE(stats["stages"][stage]["p95_ms"].get<double>(),
                  stats["stages"][stage]["p50_ms"].get<double>());
    }
    EXPECT_GT(stats["markers_per_frame"]["mean"].get<double>(), 2.0);
}

TEST(MarqReplay, WritesAPngSequence) {
    const auto dir = scratchDir("png");
    const auto result = runProgram({kMarq, "replay", generated("small.y4m").string(), "--out",
                                    (dir / "frames").string(), "--max-frames", "3"});
    ASSERT_EQ(result.exitCode, 0) << result.err;
    EXPECT_THAT(result.err, HasSubstr("using the calibration beside the video"));
    EXPECT_TRUE(std::filesystem::exists(dir / "frames" / "frame_000000.png"));
    EXPECT_TRUE(std::filesystem::exists(dir / "frames" / "frame_000002.png"));
    EXPECT_FALSE(std::filesystem::exists(dir / "frames" / "frame_000003.png"));
}

TEST(MarqTrack, JsonLinesFollowTheContract) {
    const auto result =
        runProgram({kMarq, "track", "--json", "--calib", generated("small.calib.yaml").string(),
                    "--size", "0.08", generated("small.y4m").string()});
    ASSERT_EQ(result.exitCode, 0) << result.err;
    const auto lines = jsonLines(result.out);
    ASSERT_EQ(lines.size(), 24u);
    const auto truth = marq::testing::loadGroundTruth(generated("small.json"));
    for (std::size_t f = 0; f < lines.size(); ++f) {
        const auto& line = lines[f];
        std::vector<std::string> keys;
        for (auto it = line.begin(); it != line.end(); ++it) keys.push_back(it.key());
        // nlohmann::json sorts keys; the order on the wire is checked below.
        EXPECT_THAT(keys, ::testing::UnorderedElementsAre("image", "frame", "width", "height", "ms",
                                                          "markers"));
        EXPECT_EQ(line["image"], generated("small.y4m").string());
        EXPECT_EQ(line["frame"], f);
        EXPECT_EQ(line["width"], 320);
        EXPECT_EQ(line["height"], 240);
        for (const auto& m : line["markers"]) {
            EXPECT_EQ(m["family"], "tag36h11");
            EXPECT_EQ(m["corners"].size(), 4u);
            EXPECT_EQ(m["R"].size(), 9u);
            EXPECT_EQ(m["t"].size(), 3u);
            bool inTruth = false;
            for (const auto& t : truth.frames[f].markers) {
                if (t.id != m["id"]) continue;
                inTruth = true;
                // Markers cut by the image border get extrapolated corners.
                if (t.fullyVisible) {
                    EXPECT_LT(m["err"].get<double>(), 0.5);
                }
            }
            EXPECT_TRUE(inTruth);
        }
    }
    const std::string first = result.out.substr(0, result.out.find('\n'));
    EXPECT_THAT(first, ::testing::StartsWith("{\"image\":"));
    EXPECT_THAT(first, ::testing::ContainsRegex(
                           "\\{\"image\":.*,\"frame\":0,\"width\":320,\"height\":240,\"ms\":.*,"
                           "\"markers\":\\[\\{\"family\":\"tag36h11\",\"id\":[0-9]+,\"corners\":"
                           "\\[\\[.*\\]\\],\"R\":\\[.*\\],\"t\":\\[.*\\],\"err\":"));
}

TEST(MarqTrack, PgmImageGivesTheSameDetectionsAsTheVideoFrame) {
    const auto dir = scratchDir("pgm");
    marq::capture::Y4mSource video(generated("small.y4m"));
    marq::capture::FrameRef frame;
    ASSERT_TRUE(nextFrame(video, frame));
    const auto pgm = dir / "frame0.pgm";
    {
        std::ofstream out(pgm, std::ios::binary);
        out << "P5\n# frame 0 of small.y4m\n" << frame->width << " " << frame->height << "\n255\n";
        for (int y = 0; y < frame->height; ++y)
            out.write(reinterpret_cast<const char*>(frame->luma().data + y * frame->luma().stride),
                      frame->width);
    }
    const auto fromImage = runProgram({kMarq, "track", "--json", pgm.string()});
    const auto fromVideo = runProgram({kMarq, "track", "--json", generated("small.y4m").string()});
    ASSERT_EQ(fromImage.exitCode, 0) << fromImage.err;
    const auto a = jsonLines(fromImage.out).at(0);
    const auto b = jsonLines(fromVideo.out).at(0);
    EXPECT_EQ(a["image"], pgm.string());
    EXPECT_EQ(a["frame"], 0);
    EXPECT_EQ(a["markers"], b["markers"]);
    EXPECT_GE(a["markers"].size(), 2u);
}

// The first frame of small.y4m as an 8-bit grey PNG (libpng's simplified
// writer), and its pixels.
std::vector<std::uint8_t> writeFirstFrameAsPng(const std::filesystem::path& png, int& width,
                                               int& height) {
    marq::capture::Y4mSource video(generated("small.y4m"));
    marq::capture::FrameRef frame;
    EXPECT_TRUE(nextFrame(video, frame));
    width = frame->width;
    height = frame->height;
    std::vector<std::uint8_t> grey(static_cast<std::size_t>(width) * height);
    for (int y = 0; y < height; ++y)
        std::copy_n(frame->luma().data + y * frame->luma().stride, width, grey.begin() + y * width);
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = static_cast<png_uint_32>(width);
    image.height = static_cast<png_uint_32>(height);
    image.format = PNG_FORMAT_GRAY;
    EXPECT_TRUE(png_image_write_to_file(&image, png.c_str(), 0, grey.data(), 0, nullptr))
        << image.message;
    return grey;
}

// An RGB PNG read back through libpng's simplified reader.
struct RgbPicture {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;
    std::array<int, 3> at(int x, int y) const {
        const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
};
RgbPicture readRgbPng(const std::filesystem::path& file) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    RgbPicture picture;
    if (!png_image_begin_read_from_file(&image, file.c_str())) {
        ADD_FAILURE() << file << ": " << image.message;
        return picture;
    }
    image.format = PNG_FORMAT_RGB;
    picture.width = static_cast<int>(image.width);
    picture.height = static_cast<int>(image.height);
    picture.rgb.resize(PNG_IMAGE_SIZE(image));
    EXPECT_TRUE(png_image_finish_read(&image, nullptr, picture.rgb.data(), 0, nullptr))
        << image.message;
    return picture;
}

TEST(MarqTrack, PngImageGivesTheSameDetectionsAsTheVideoFrame) {
    const auto dir = scratchDir("png");
    int width = 0, height = 0;
    writeFirstFrameAsPng(dir / "frame0.png", width, height);
    const auto fromImage = runProgram({kMarq, "track", "--json", (dir / "frame0.png").string()});
    const auto fromVideo = runProgram({kMarq, "track", "--json", generated("small.y4m").string()});
    ASSERT_EQ(fromImage.exitCode, 0) << fromImage.err;
    const auto a = jsonLines(fromImage.out).at(0);
    EXPECT_EQ(a["width"], width);
    EXPECT_EQ(a["markers"], jsonLines(fromVideo.out).at(0)["markers"]);
    EXPECT_GE(a["markers"].size(), 2u);
}

TEST(MarqTrack, AnnotateDrawsTheDetectionsOnTheImage) {
    const auto dir = scratchDir("annotate");
    int width = 0, height = 0;
    const std::vector<std::uint8_t> grey = writeFirstFrameAsPng(dir / "in.png", width, height);
    const auto out = dir / "annotated.png";
    const auto result = runProgram(
        {kMarq, "track", "--json", "--annotate", out.string(), (dir / "in.png").string()});
    ASSERT_EQ(result.exitCode, 0) << result.err;
    ASSERT_TRUE(std::filesystem::exists(out));
    EXPECT_FALSE(std::filesystem::exists(out.string() + ".tmp"));
    const RgbPicture picture = readRgbPng(out);
    ASSERT_EQ(picture.width, width);
    ASSERT_EQ(picture.height, height);

    const auto markers = jsonLines(result.out).at(0)["markers"];
    ASSERT_GE(markers.size(), 2u);
    const std::array<int, 3> outline = {0x00, 0xFF, 0x00};  // gfx::palette::kOutline
    const std::array<int, 3> corner0 = {0xFF, 0x00, 0xFF};  // gfx::palette::kFirstCorner
    for (const auto& marker : markers) {
        std::array<std::array<double, 2>, 4> c{};
        for (int i = 0; i < 4; ++i) c[i] = {marker["corners"][i][0], marker["corners"][i][1]};
        // A third and two thirds along each edge: away from the corner dots
        // and from the id label in the middle. The 2 px line is drawn on
        // whole pixels, so it passes within a pixel of the exact edge.
        auto outlineNear = [&](int x, int y) {
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if (picture.at(x + dx, y + dy) == outline) return true;
            return false;
        };
        for (int i = 0; i < 4; ++i) {
            for (const double t : {1.0 / 3.0, 2.0 / 3.0}) {
                const auto& a = c[i];
                const auto& b = c[(i + 1) % 4];
                const int x = static_cast<int>(std::lround(a[0] + t * (b[0] - a[0])));
                const int y = static_cast<int>(std::lround(a[1] + t * (b[1] - a[1])));
                EXPECT_TRUE(outlineNear(x, y)) << "edge " << i << " at (" << x << ", " << y << ")";
            }
        }
        const int x0 = static_cast<int>(std::lround(c[0][0]));
        const int y0 = static_cast<int>(std::lround(c[0][1]));
        EXPECT_EQ(picture.at(x0, y0), corner0) << "corner 0 of id " << marker["id"];
    }
    // Elsewhere the picture is the input, grey.
    int unchanged = 0;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const int v = grey[static_cast<std::size_t>(y) * width + x];
            unchanged += picture.at(x, y) == std::array<int, 3>{v, v, v};
        }
    }
    EXPECT_GT(unchanged, width * height * 9 / 10);
}

TEST(MarqTrack, AnnotateNeedsOneImage) {
    const auto result =
        runProgram({kMarq, "track", "--annotate", "out.png", generated("small.y4m").string()});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(result.err, HasSubstr("--annotate needs exactly one image input"));
}

TEST(BadInput, BadStillImagesNameTheFile) {
    const auto dir = scratchDir("bad_stills");
    const auto png = dir / "broken.png";
    // The signature and the start of IHDR's length and type, nothing more.
    const char truncated[] = "\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR";
    std::ofstream(png, std::ios::binary).write(truncated, sizeof truncated - 1);
    auto result = runProgram({kMarq, "track", png.string()});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_EQ(result.signal, 0);
    EXPECT_THAT(result.err, HasSubstr(png.string() + ": byte "));
    EXPECT_THAT(result.err, HasSubstr("bad PNG: truncated"));
    const auto jpeg = dir / "broken.jpg";
    std::ofstream(jpeg, std::ios::binary) << "not a jpeg";
    result = runProgram({kMarq, "track", jpeg.string()});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err, HasSubstr(jpeg.string() + ": byte 0: "));
}

TEST(BadInput, TruncatedVideoNamesTheFrameAndByte) {
    const auto dir = scratchDir("truncated");
    const auto truncated = dir / "truncated.y4m";
    std::filesystem::copy_file(generated("small.y4m"), truncated);
    std::filesystem::resize_file(truncated, std::filesystem::file_size(truncated) - 1000);
    for (const std::string command : {"replay", "track"}) {
        const auto result = runProgram({kMarq, command, truncated.string()});
        EXPECT_EQ(result.exitCode, 1) << command;
        EXPECT_EQ(result.signal, 0);
        EXPECT_THAT(result.err, HasSubstr(truncated.string() + ": byte "));
        EXPECT_THAT(result.err, HasSubstr("frame 23: truncated"));
    }
}

TEST(BadInput, MalformedVideoHeader) {
    const auto dir = scratchDir("malformed");
    const auto bad = dir / "bad.y4m";
    std::ofstream(bad) << "YUV4MPEG2 W320 Hx F30:1\nFRAME\n";
    const auto result = runProgram({kMarq, "replay", bad.string()});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err, HasSubstr(bad.string() + ": byte "));
    const auto notVideo = runProgram({kMarq, "replay", generated("small.json").string()});
    EXPECT_EQ(notVideo.exitCode, 1);
    EXPECT_THAT(notVideo.err, HasSubstr("not a YUV4MPEG2 file"));
}

TEST(BadInput, WrongCalibrationFile) {
    const auto dir = scratchDir("calib");
    const auto notCalib = dir / "camera.yaml";
    std::ofstream(notCalib) << "%YAML:1.0\n---\nimage_width: 320\nimage_height: 240\n";
    auto result = runProgram({kMarq, "replay", generated("small.y4m").string(), "--calib",
                              notCalib.string(), "--no-compose"});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err, HasSubstr(notCalib.string()));
    EXPECT_THAT(result.err, HasSubstr("camera_matrix"));

    result = runProgram({kMarq, "track", "--calib", (dir / "missing.yaml").string(),
                         generated("small.y4m").string()});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err, HasSubstr("missing.yaml"));
}

TEST(BadInput, UnknownOptionsAndCommands) {
    auto result = runProgram({kMarq, "replay", "--fast"});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(result.err, HasSubstr("unknown option '--fast'"));
    EXPECT_THAT(result.err, HasSubstr("(see 'marq replay --help')"));
    result = runProgram({kMarq, "dance"});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(result.err, HasSubstr("unknown command 'dance'"));
    result = runProgram({kMarq, "track", "--json", "picture.gif"});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err, HasSubstr("unsupported input"));
    result = runProgram({kMarq, "synth", "--out", "x.y4m", "--frames", "many"});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(result.err, HasSubstr("'--frames' expects an integer"));
    result = runProgram({kMarqd, "--bogus"});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(result.err, HasSubstr("unknown option '--bogus'"));
}

TEST(Help, EveryProgramAndCommandHasIt) {
    for (const auto& args : std::vector<std::vector<std::string>>{{kMarq, "--help"},
                                                                  {kMarq, "replay", "--help"},
                                                                  {kMarq, "track", "--help"},
                                                                  {kMarq, "synth", "--help"},
                                                                  {kMarq, "record", "--help"},
                                                                  {kMarqd, "--help"}}) {
        const auto result = runProgram(args);
        EXPECT_EQ(result.exitCode, 0) << args.back();
        EXPECT_THAT(result.out, HasSubstr("usage:"));
    }
}

// marqd under a stand-in service manager: READY=1 after the first frame on
// $NOTIFY_SOCKET, a clean exit on SIGTERM.
TEST(Marqd, NotifiesReadinessAndStopsOnSigterm) {
    const auto dir = scratchDir("marqd");
    const auto socketPath = dir / "notify.sock";
    const int sock = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    ASSERT_GE(sock, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", socketPath.c_str());
    ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    timeval timeout{20, 0};
    setsockopt(sock, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);

    const auto config = dir / "marqd.yaml";
    std::ofstream(config) << "source:\n  path: " << generated("small.y4m").string()
                          << "\n  pacing: realtime\n  loop: true\n"
                          << "camera:\n  calibration: " << generated("small.calib.yaml").string()
                          << "\ntracker:\n  marker_size: 0.08\nstats: stats.json\n";
    const pid_t pid = marq::testing::startProgram(
        {kMarqd, "--config", config.string()}, {{"NOTIFY_SOCKET", socketPath.string()}}, "marqd");
    std::string messages;
    char buffer[512];
    while (messages.find("READY=1") == std::string::npos) {
        const ssize_t n = ::recv(sock, buffer, sizeof buffer, 0);
        if (n <= 0) break;
        messages.append(buffer, static_cast<std::size_t>(n));
    }
    EXPECT_THAT(messages, HasSubstr("READY=1"));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(pid, SIGTERM);
    const auto result = marq::testing::waitProgram(pid, "marqd");
    ::close(sock);
    EXPECT_EQ(result.exitCode, 0) << result.err;
    EXPECT_THAT(result.err, HasSubstr("stopping after"));
    // Statistics are written on a clean stop.
    std::ifstream statsFile(dir / "stats.json");
    ASSERT_TRUE(statsFile.good());
    const auto stats = nlohmann::json::parse(statsFile);
    EXPECT_GE(stats["frames"].get<int>(), 1);
}

// marqd --check: one OK line and exit 0 for a good file, FILE:LINE errors
// and exit 2 for a bad one; the devices it names are never opened.
TEST(Marqd, CheckValidatesAConfigurationWithoutItsDevices) {
    const auto dir = scratchDir("marqd-check");
    const auto good = dir / "good.yaml";
    std::ofstream(good) << "source:\n  type: v4l2\n  device: /dev/marq-no-such-camera\n"
                        << "compositor:\n  backend: kms\n  device: /dev/dri/marq-no-such-card\n";
    auto result = runProgram({kMarqd, "--check", good.string()});
    EXPECT_EQ(result.exitCode, 0) << result.err;
    EXPECT_EQ(result.out, good.string() + ": OK (source v4l2, tracker marq, compositor kms)\n");
    EXPECT_EQ(result.err, "");

    const auto bad = dir / "bad.yaml";
    std::ofstream(bad) << "source:\n  type: y4m\n  path: missing.y4m\ncamera:\n"
                       << "  calibration: missing.calib.yaml\n";
    result = runProgram({kMarqd, "--check", bad.string()});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_EQ(result.out, "");
    EXPECT_THAT(result.err, HasSubstr(bad.string() + ":3: source.path: no such file"));
    EXPECT_THAT(result.err, HasSubstr(bad.string() + ":5: camera.calibration: "));
}

// The build host has no camera: marq cameras says so and succeeds. A machine
// with video nodes has nothing to show here (hil/scenarios/devices.sh lists
// vivid's on the board).
TEST(MarqCameras, SaysSoWhenThereIsNone) {
    for (const auto& entry : std::filesystem::directory_iterator("/dev"))
        if (entry.path().filename().string().rfind("video", 0) == 0)
            GTEST_SKIP() << "this machine has " << entry.path();
    const auto result = runProgram({kMarq, "cameras"});
    EXPECT_EQ(result.exitCode, 0) << result.err;
    EXPECT_THAT(result.out, StartsWith("no cameras (no V4L2 video capture node in /dev"));
}

// The shipped demo configuration, as scripts/demo and the installed
// /usr/share/marq/demo.yaml give it to marqd: the demo video once through.
TEST(Marqd, RunsTheShippedDemoConfiguration) {
    const auto result =
        runProgram({kMarqd, "--config", std::string(MARQ_SOURCE_DIR) + "/services/demo.yaml"},
                   {{"MARQ_DEMO_DIR", generated("demo").string()}});
    EXPECT_EQ(result.exitCode, 0) << result.err;
    EXPECT_THAT(result.err,
                HasSubstr("source demo: " + (generated("demo") / "demo-v1.y4m").string()));
    EXPECT_THAT(result.err, HasSubstr("stopped: 150 frames"));
}

}  // namespace

namespace {

TEST(MarqRecord, ARawRecordingReplaysBitExactly) {
    const auto dir = scratchDir("record");
    const auto raw = dir / "session.raw";
    const auto liveTrack = dir / "live.jsonl";
    auto result = runProgram({kMarq, "record", generated("small.y4m").string(), "--out",
                              raw.string(), "--track", liveTrack.string()});
    ASSERT_EQ(result.exitCode, 0) << result.err;
    EXPECT_THAT(result.out, HasSubstr("recorded 24 frames (320x240 yuv420)"));

    // What the tracker saw while recording is what it sees on the replay.
    const auto replayTrack = runProgram({kMarq, "track", "--json", raw.string()});
    ASSERT_EQ(replayTrack.exitCode, 0) << replayTrack.err;
    const auto recordedLive = jsonLines(marq::testing::slurp(liveTrack.string()));
    const auto replayedLines = jsonLines(replayTrack.out);
    ASSERT_EQ(recordedLive.size(), 24u);
    ASSERT_EQ(replayedLines.size(), recordedLive.size());
    std::size_t markersSeen = 0;
    for (std::size_t i = 0; i < recordedLive.size(); ++i) {
        EXPECT_EQ(recordedLive[i]["markers"], replayedLines[i]["markers"]) << i;
        markersSeen += recordedLive[i]["markers"].size();
    }
    EXPECT_GT(markersSeen, 24u);

    // The tracker sees exactly what it saw on the original.
    const std::string calib = generated("small.calib.yaml").string();
    const auto live = runProgram({kMarq, "track", "--json", "--calib", calib, "--size", "0.08",
                                  generated("small.y4m").string()});
    const auto replayed =
        runProgram({kMarq, "track", "--json", "--calib", calib, "--size", "0.08", raw.string()});
    ASSERT_EQ(replayed.exitCode, 0) << replayed.err;
    const auto a = jsonLines(live.out), b = jsonLines(replayed.out);
    ASSERT_EQ(a.size(), 24u);
    ASSERT_EQ(b.size(), a.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i]["markers"], b[i]["markers"]) << i;

    // And back to Y4M: the same bytes as the video it came from.
    const auto back = dir / "back.y4m";
    result = runProgram({kMarq, "record", raw.string(), "--out", back.string()});
    ASSERT_EQ(result.exitCode, 0) << result.err;
    EXPECT_EQ(marq::testing::slurp(back.string()),
              marq::testing::slurp(generated("small.y4m").string()));

    // The pipeline plays it too.
    result = runProgram(
        {kMarq, "replay", raw.string(), "--calib", calib, "--size", "0.08", "--no-compose"});
    ASSERT_EQ(result.exitCode, 0) << result.err;
    EXPECT_THAT(result.out, HasSubstr("frames 24"));
}

TEST(MarqRecord, RefusesWhatItCannotWrite) {
    auto result = runProgram({kMarq, "record", generated("small.y4m").string()});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(result.err, HasSubstr("--out FILE.raw|FILE.y4m is required"));
    result = runProgram({kMarq, "record", generated("small.y4m").string(), "--out", "x.mp4"});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(result.err, HasSubstr("must end in .raw or .y4m"));
}

}  // namespace
