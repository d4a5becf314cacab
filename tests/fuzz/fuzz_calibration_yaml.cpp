// Camera calibrations (base/calibration.cpp): OpenCV and ROS camera_info YAML.
#include "fuzz_input.h"
#include "marq/base/calibration.h"
#include "marq/base/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("calibration.yaml", marq::fuzz::asText(data, size));
    try {
        (void)marq::loadCalibration(file);
    } catch (const marq::Error&) {
    }
    return 0;
}
