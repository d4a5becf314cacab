#include "marq/gfx/compositor.h"

#include <string>

#include "marq/base/error.h"
#include "software/software_compositor.h"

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
    throw Error("unknown compositor backend \"" + config.backend + "\" (known backends: software)");
}

}  // namespace marq::gfx
