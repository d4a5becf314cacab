// The KMS backend without a display: a clear error naming what is missing.
// Real modesetting and page flips are checked on the emulated board
// (hil/scenarios/kms-vkms.sh).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "marq/base/error.h"
#include "marq/gfx/compositor.h"

namespace marq::gfx {
namespace {

TEST(Kms, WithoutADeviceTheErrorSaysWhy) {
    const auto names = compositorBackends();
    if (std::find(names.begin(), names.end(), "kms") == names.end()) {
        GTEST_SKIP() << "built without MARQ_WITH_KMS";
    }
    CompositorConfig config;
    config.backend = "kms";
    config.width = 64;
    config.height = 48;
    config.device = "/nonexistent/card9";
    try {
        createCompositor(config);
        FAIL() << "a missing device must be an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/card9"), std::string::npos) << e.what();
    }
    if (std::filesystem::exists("/dev/dri")) GTEST_SKIP() << "this machine has /dev/dri";
    config.device.clear();
    try {
        createCompositor(config);
        FAIL() << "no DRM device must be an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no DRM device"), std::string::npos) << e.what();
    }
}

TEST(Kms, PlanesMustBeAutoOrOne) {
    const auto names = compositorBackends();
    if (std::find(names.begin(), names.end(), "kms") == names.end()) {
        GTEST_SKIP() << "built without MARQ_WITH_KMS";
    }
    CompositorConfig config;
    config.backend = "kms";
    config.width = 64;
    config.height = 48;
    config.planes = "two";
    try {
        createCompositor(config);
        FAIL() << "planes: two must be an error";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("compositor.planes is \"two\""), std::string::npos) << message;
        EXPECT_NE(message.find("auto"), std::string::npos) << message;
    }
}

// egl-kms needs a DRM device before GBM and EGL come into play: without one
// the error says so, under the backend's name.
TEST(EglKms, WithoutADeviceTheErrorSaysWhy) {
    const auto names = compositorBackends();
    if (std::find(names.begin(), names.end(), "egl-kms") == names.end()) {
        GTEST_SKIP() << "built without MARQ_WITH_EGL and MARQ_WITH_KMS";
    }
    CompositorConfig config;
    config.backend = "egl-kms";
    config.width = 64;
    config.height = 48;
    config.device = "/nonexistent/card9";
    try {
        createCompositor(config);
        FAIL() << "a missing device must be an error";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_EQ(message.rfind("egl-kms: ", 0), 0U) << message;
        EXPECT_NE(message.find("/nonexistent/card9"), std::string::npos) << message;
    }
    if (std::filesystem::exists("/dev/dri")) GTEST_SKIP() << "this machine has /dev/dri";
    config.device.clear();
    try {
        createCompositor(config);
        FAIL() << "no DRM device must be an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no DRM device"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace marq::gfx
