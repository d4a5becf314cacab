#pragma once
// What the golden-image tests share: a compositor of a given backend (or the
// reason the EGL one cannot run here) and the per-pixel distance they judge.

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <string>

#include "marq/base/error.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/framebuffer.h"

namespace marq::gfx::test {

/// The EGL compositor made by `make` (a function of the backend name), or
/// nullptr with `reason` set when it cannot run here: not built, under
/// qemu-user (llvmpipe's JIT is not exercised there) or no EGL display.
template <typename Make>
std::unique_ptr<Compositor> makeEglOrSayWhy(const Make& make, std::string& reason) {
    const auto names = compositorBackends();
    if (std::find(names.begin(), names.end(), "egl") == names.end()) {
        reason = "built without MARQ_WITH_EGL";
        return nullptr;
    }
    if (std::string(MARQ_EMULATOR).size() > 0) {
        reason = "under an emulator (" + std::string(MARQ_EMULATOR) +
                 "): llvmpipe's JIT is not exercised under qemu-user";
        return nullptr;
    }
    try {
        return make("egl");
    } catch (const Error& e) {
        reason = std::string("no EGL display: ") + e.what();
        return nullptr;
    }
}

/// The largest difference of the two pixels' red, green and blue.
inline int channelDiff(Xrgb a, Xrgb b) {
    int worst = 0;
    for (int shift : {0, 8, 16}) {
        worst = std::max(worst, std::abs(static_cast<int>((a >> shift) & 0xFF) -
                                         static_cast<int>((b >> shift) & 0xFF)));
    }
    return worst;
}

}  // namespace marq::gfx::test
