#include "fake_gpio_backend.h"

#include "gpio_backend.h"
#include "marq/base/error.h"

namespace marq::hal {
namespace fake {

Chip& chip() {
    static Chip theChip;
    return theChip;
}

void reset() { chip() = Chip{}; }

std::string setsOf(unsigned offset) {
    std::string levels;
    for (const LineEvent& e : chip().events) {
        if (e.kind != LineEvent::Set || e.offset != offset) continue;
        levels += levels.empty() ? "" : " ";
        levels += e.physical ? "1" : "0";
    }
    return levels;
}

}  // namespace fake

namespace {

class FakeRequest final : public LineRequest {
public:
    FakeRequest(unsigned offset, const RequestSettings& settings) : offset_(offset) {
        fake::Chip& c = fake::chip();
        if (settings.direction == LineDirection::Output)
            c.physical[offset] = settings.initialPhysical;
        c.events.push_back({fake::LineEvent::Requested, offset, c.physical[offset]});
    }
    ~FakeRequest() override {
        fake::chip().events.push_back({fake::LineEvent::Released, offset_, false});
    }
    FakeRequest(const FakeRequest&) = delete;
    FakeRequest& operator=(const FakeRequest&) = delete;

    bool physical() override { return fake::chip().physical[offset_]; }
    void setPhysical(bool value) override {
        fake::Chip& c = fake::chip();
        if (c.failingSets.count(offset_) != 0)
            throw Error("cannot set fake offset " + std::to_string(offset_) + ": EIO");
        c.physical[offset_] = value;
        c.events.push_back({fake::LineEvent::Set, offset_, value});
    }
    int eventFd() const override { return -1; }
    void readEdges(std::vector<LevelSample>&) override {}

private:
    unsigned offset_;
};

}  // namespace

namespace backend {

std::string name() { return "fake (tests/hal)"; }

GpioChipInfo chipInfo(const std::string& path) {
    if (path != fake::kChipPath) throw Error("no fake chip " + path);
    GpioChipInfo info{path, "fake-gpiochip", "fake", {}};
    for (unsigned i = 0; i < fake::kLines; ++i)
        info.lines.push_back({i, "", "", false, false, false});
    return info;
}

std::unique_ptr<LineRequest> request(const LineAddress& address, const RequestSettings& settings) {
    return std::make_unique<FakeRequest>(address.offset, settings);
}

}  // namespace backend
}  // namespace marq::hal
