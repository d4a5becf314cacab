// MorphAnimator: keyframed morph target weights for a scene file, sampled
// into a float list that connects into a Gltf node's weights.
#include <string>

#include "marq/base/error.h"
#include "marq/gfx/scene_nodes.h"

namespace marq::gfx::scene {

void MorphAnimator::prepare(const PrepareContext& /*context*/) {
    const std::size_t keys = times.get().size();
    if (keys == 0) throw Error("field times is empty: an animation needs at least one key");
    const std::string& name = interpolation.selectedName();
    const Interpolation interp = name == "step"    ? Interpolation::Step
                                 : name == "cubic" ? Interpolation::CubicSpline
                                                   : Interpolation::Linear;
    const std::size_t perKey = interp == Interpolation::CubicSpline ? 3 : 1;
    const std::size_t numbers = keyWeights.get().size();
    if (numbers == 0 || numbers % (keys * perKey) != 0) {
        throw Error("field keyWeights has " + std::to_string(numbers) +
                    " numbers, expected the same number of weights for each of the " +
                    std::to_string(keys) + " keys" +
                    (perKey == 3 ? " (cubic: in-tangents, values, out-tangents per key)" : ""));
    }
    track_ = {};
    track_.times = times.get();
    track_.values = keyWeights.get();
    track_.width = numbers / (keys * perKey);
    track_.interpolation = interp;
    checkTrack(track_, "MorphAnimator");
    // Sized once: sampling and setting the output reuse the storage.
    sampled_.assign(track_.width, 0.0F);
    sampleWeights(track_, 0.0F, sampled_);
    weights.setValue(sampled_);
}

void MorphAnimator::update(const FrameInput& frame) {
    if (track_.empty()) return;
    sampleWeights(track_, animationTime(frame.timeS * speed.get(), track_.duration(), loop.get()),
                  sampled_);
    if (sampled_ != weights.get()) weights.setValue(sampled_);
}

}  // namespace marq::gfx::scene
