#include "marq/gfx/compositor.h"

#include <string>
#include <vector>

#include "marq/base/error.h"
#include "software/software_compositor.h"
#ifdef MARQ_WITH_KMS
#include "kms/kms_compositor.h"
#endif
#ifdef MARQ_WITH_EGL
#include "egl/egl_compositor.h"
#endif

namespace marq::gfx {
namespace {

// Larger than any display or sensor marq drives; a bigger value is a typo and
// would otherwise ask for gigabytes of framebuffer.
constexpr int kMaxDimension = 16384;

}  // namespace

std::unique_ptr<Compositor> createCompositor(const CompositorConfig& config) {
    if (config.width <= 0 || config.height <= 0 || config.width > kMaxDimension ||
        config.height > kMaxDimension) {
        throw Error("compositor size " + std::to_string(config.width) + "x" +
                    std::to_string(config.height) + " is invalid: width and height must be 1.." +
                    std::to_string(kMaxDimension));
    }
    if (config.backend == "software") return std::make_unique<SoftwareCompositor>(config);
#ifdef MARQ_WITH_KMS
    if (config.backend == "kms") return createKmsCompositor(config);
#endif
#ifdef MARQ_WITH_EGL
    if (config.backend == "egl") return createEglCompositor(config);
#endif
#if defined(MARQ_WITH_EGL) && defined(MARQ_WITH_KMS)
    if (config.backend == "egl-kms") return createEglKmsCompositor(config);
#endif
    std::string known;
    for (const std::string& name : compositorBackends())
        known += (known.empty() ? "" : ", ") + name;
    throw Error("unknown compositor backend \"" + config.backend + "\" (known backends: " + known +
                ")");
}

std::vector<std::string> compositorBackends() {
    std::vector<std::string> names{"software"};
#ifdef MARQ_WITH_KMS
    names.emplace_back("kms");
#endif
#ifdef MARQ_WITH_EGL
    names.emplace_back("egl");
#endif
#if defined(MARQ_WITH_EGL) && defined(MARQ_WITH_KMS)
    names.emplace_back("egl-kms");
#endif
    return names;
}

}  // namespace marq::gfx
