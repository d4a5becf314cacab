// The libgpiod v1.6 backend (Debian 12). v1.6 speaks the kernel's GPIO uAPI
// v1 and has no debounce; gpio_lines.cpp debounces for both versions.

#include <fcntl.h>
#include <gpiod.h>

#include <array>
#include <cerrno>

#include "gpio_backend.h"
#include "marq/base/error.h"

namespace marq::hal {
namespace {

struct ChipCloser {
    void operator()(gpiod_chip* chip) const { gpiod_chip_close(chip); }
};
using ChipPtr = std::unique_ptr<gpiod_chip, ChipCloser>;

ChipPtr openChip(const std::string& path) {
    ChipPtr chip(gpiod_chip_open(path.c_str()));
    if (!chip) throw Error::fromErrno("cannot open GPIO chip " + path, errno);
    return chip;
}

std::string orEmpty(const char* s) { return s ? s : ""; }

int biasFlags(LineBias bias) {
    switch (bias) {
        case LineBias::AsIs: return 0;
        case LineBias::Disabled: return GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE;
        case LineBias::PullUp: return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
        case LineBias::PullDown: return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
    }
    return 0;
}

class LineRequestV1 final : public LineRequest {
public:
    LineRequestV1(const LineAddress& address, const RequestSettings& settings)
        : chip_(openChip(address.chipPath)), address_(address) {
        line_ = gpiod_chip_get_line(chip_.get(), address.offset);
        if (!line_)
            throw Error::fromErrno(address.chipPath + " offset " + std::to_string(address.offset),
                                   errno);
        gpiod_line_request_config config{};
        config.consumer = settings.consumer.c_str();
        config.flags = biasFlags(settings.bias);
        config.request_type = settings.direction == LineDirection::Output
                                  ? GPIOD_LINE_REQUEST_DIRECTION_OUTPUT
                                  : GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES;
        if (gpiod_line_request(line_, &config, settings.initialPhysical ? 1 : 0) != 0) {
            const int err = errno;
            throw Error::fromErrno(
                "cannot request " + address.chipPath + " offset " + std::to_string(address.offset) +
                    (err == EBUSY ? " (held by '" + orEmpty(gpiod_line_consumer(line_)) + "')"
                                  : ""),
                err);
        }
        if (settings.direction == LineDirection::Input) {
            eventFd_ = gpiod_line_event_get_fd(line_);
            // Drained without blocking: the caller polls the fd first, but a
            // wake-up without an event must not stall the loop.
            const int flags = fcntl(eventFd_, F_GETFL);
            if (flags < 0 || fcntl(eventFd_, F_SETFL, flags | O_NONBLOCK) < 0)
                throw Error::fromErrno("gpio: fcntl O_NONBLOCK", errno);
        }
    }
    ~LineRequestV1() override { gpiod_line_release(line_); }
    LineRequestV1(const LineRequestV1&) = delete;
    LineRequestV1& operator=(const LineRequestV1&) = delete;

    bool physical() override {
        const int v = gpiod_line_get_value(line_);
        if (v < 0) throw Error::fromErrno("cannot read " + where(), errno);
        return v != 0;
    }
    void setPhysical(bool value) override {
        if (gpiod_line_set_value(line_, value ? 1 : 0) != 0)
            throw Error::fromErrno("cannot set " + where(), errno);
    }
    int eventFd() const override { return eventFd_; }
    void readEdges(std::vector<LevelSample>& out) override {
        if (eventFd_ < 0) return;
        std::array<gpiod_line_event, 16> events{};
        for (;;) {
            const int n = gpiod_line_event_read_fd_multiple(eventFd_, events.data(),
                                                            static_cast<unsigned>(events.size()));
            if (n < 0) {
                if (errno == EAGAIN || errno == EINTR) return;
                throw Error::fromErrno("cannot read edge events of " + where(), errno);
            }
            for (int i = 0; i < n; ++i) {
                const auto& e = events[static_cast<std::size_t>(i)];
                out.push_back(
                    {static_cast<std::int64_t>(e.ts.tv_sec) * 1'000'000'000 + e.ts.tv_nsec,
                     e.event_type == GPIOD_LINE_EVENT_RISING_EDGE});
            }
            if (n < static_cast<int>(events.size())) return;
        }
    }

private:
    std::string where() const {
        return address_.chipPath + " offset " + std::to_string(address_.offset);
    }
    ChipPtr chip_;
    LineAddress address_;
    gpiod_line* line_ = nullptr;
    int eventFd_ = -1;
};

}  // namespace

namespace backend {

std::string name() { return std::string("libgpiod ") + gpiod_version_string() + " (API v1)"; }

GpioChipInfo chipInfo(const std::string& path) {
    ChipPtr chip = openChip(path);
    GpioChipInfo info;
    info.path = path;
    info.name = orEmpty(gpiod_chip_name(chip.get()));
    info.label = orEmpty(gpiod_chip_label(chip.get()));
    const unsigned n = gpiod_chip_num_lines(chip.get());
    info.lines.reserve(n);
    for (unsigned offset = 0; offset < n; ++offset) {
        gpiod_line* line = gpiod_chip_get_line(chip.get(), offset);
        if (!line) throw Error::fromErrno(path + " offset " + std::to_string(offset), errno);
        GpioLineInfo l;
        l.offset = offset;
        l.name = orEmpty(gpiod_line_name(line));
        l.consumer = orEmpty(gpiod_line_consumer(line));
        l.used = gpiod_line_is_used(line);
        l.output = gpiod_line_direction(line) == GPIOD_LINE_DIRECTION_OUTPUT;
        l.activeLow = gpiod_line_active_state(line) == GPIOD_LINE_ACTIVE_STATE_LOW;
        info.lines.push_back(std::move(l));
    }
    return info;
}

std::unique_ptr<LineRequest> request(const LineAddress& address, const RequestSettings& settings) {
    return std::make_unique<LineRequestV1>(address, settings);
}

}  // namespace backend
}  // namespace marq::hal
