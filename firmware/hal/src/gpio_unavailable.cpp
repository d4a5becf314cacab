// Built without libgpiod (MARQ_WITH_GPIOD=OFF or libgpiod-dev missing): the
// board file still parses and `marq gpio` still answers --help, but no line
// can be opened.

#include "gpio_backend.h"
#include "marq/base/error.h"

namespace marq::hal {
namespace backend {

std::string name() { return "none (built without libgpiod)"; }

GpioChipInfo chipInfo(const std::string& path) {
    throw Error("cannot open GPIO chip " + path +
                ": marq was built without libgpiod (MARQ_WITH_GPIOD=OFF)");
}

std::unique_ptr<LineRequest> request(const LineAddress& address, const RequestSettings&) {
    throw Error("cannot request " + address.chipPath +
                ": marq was built without libgpiod (MARQ_WITH_GPIOD=OFF)");
}

}  // namespace backend
}  // namespace marq::hal
