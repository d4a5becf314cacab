// The libgpiod v2 backend (Yocto scarthgap and later ship 2.1). Compiled
// only when the installed libgpiod is 2.x (firmware/hal/CMakeLists.txt).
// The kernel could debounce here (gpiod_line_settings_set_debounce_period_us),
// but the project debounces in gpio_lines.cpp so that v1.6 and v2 boards
// behave alike; edge timestamps are asked for on the monotonic clock, the
// one the debouncer compares with.

#include <gpiod.h>

#include <cerrno>

#include "gpio_backend.h"
#include "marq/base/error.h"

namespace marq::hal {
namespace {

template <typename T, void (*Free)(T*)>
struct Freer {
    void operator()(T* p) const { Free(p); }
};
using ChipPtr = std::unique_ptr<gpiod_chip, Freer<gpiod_chip, gpiod_chip_close>>;
using ChipInfoPtr = std::unique_ptr<gpiod_chip_info, Freer<gpiod_chip_info, gpiod_chip_info_free>>;
using LineInfoPtr = std::unique_ptr<gpiod_line_info, Freer<gpiod_line_info, gpiod_line_info_free>>;
using SettingsPtr =
    std::unique_ptr<gpiod_line_settings, Freer<gpiod_line_settings, gpiod_line_settings_free>>;
using LineConfigPtr =
    std::unique_ptr<gpiod_line_config, Freer<gpiod_line_config, gpiod_line_config_free>>;
using RequestConfigPtr =
    std::unique_ptr<gpiod_request_config, Freer<gpiod_request_config, gpiod_request_config_free>>;
using RequestPtr =
    std::unique_ptr<gpiod_line_request, Freer<gpiod_line_request, gpiod_line_request_release>>;
using EventBufferPtr =
    std::unique_ptr<gpiod_edge_event_buffer,
                    Freer<gpiod_edge_event_buffer, gpiod_edge_event_buffer_free>>;

constexpr std::size_t kEventBatch = 16;

ChipPtr openChip(const std::string& path) {
    ChipPtr chip(gpiod_chip_open(path.c_str()));
    if (!chip) throw Error::fromErrno("cannot open GPIO chip " + path, errno);
    return chip;
}

std::string orEmpty(const char* s) { return s ? s : ""; }

gpiod_line_bias biasOf(LineBias bias) {
    switch (bias) {
        case LineBias::AsIs: return GPIOD_LINE_BIAS_AS_IS;
        case LineBias::Disabled: return GPIOD_LINE_BIAS_DISABLED;
        case LineBias::PullUp: return GPIOD_LINE_BIAS_PULL_UP;
        case LineBias::PullDown: return GPIOD_LINE_BIAS_PULL_DOWN;
    }
    return GPIOD_LINE_BIAS_AS_IS;
}

template <typename T>
T checked(T p, const std::string& what) {
    if (!p) throw Error::fromErrno(what, errno);
    return p;
}

class LineRequestV2 final : public LineRequest {
public:
    LineRequestV2(const LineAddress& address, const RequestSettings& settings) : address_(address) {
        ChipPtr chip = openChip(address.chipPath);
        SettingsPtr lineSettings(checked(gpiod_line_settings_new(), "gpiod_line_settings_new"));
        const bool output = settings.direction == LineDirection::Output;
        if (gpiod_line_settings_set_direction(
                lineSettings.get(),
                output ? GPIOD_LINE_DIRECTION_OUTPUT : GPIOD_LINE_DIRECTION_INPUT) != 0 ||
            gpiod_line_settings_set_bias(lineSettings.get(), biasOf(settings.bias)) != 0)
            throw Error::fromErrno("gpio: line settings", errno);
        if (output) {
            if (gpiod_line_settings_set_output_value(
                    lineSettings.get(), settings.initialPhysical ? GPIOD_LINE_VALUE_ACTIVE
                                                                 : GPIOD_LINE_VALUE_INACTIVE) != 0)
                throw Error::fromErrno("gpio: output value", errno);
        } else if (gpiod_line_settings_set_edge_detection(lineSettings.get(),
                                                          GPIOD_LINE_EDGE_BOTH) != 0 ||
                   gpiod_line_settings_set_event_clock(lineSettings.get(),
                                                       GPIOD_LINE_CLOCK_MONOTONIC) != 0) {
            throw Error::fromErrno("gpio: edge settings", errno);
        }
        LineConfigPtr lineConfig(checked(gpiod_line_config_new(), "gpiod_line_config_new"));
        const unsigned offset = address.offset;
        if (gpiod_line_config_add_line_settings(lineConfig.get(), &offset, 1, lineSettings.get()) !=
            0)
            throw Error::fromErrno("gpio: line config", errno);
        RequestConfigPtr requestConfig(
            checked(gpiod_request_config_new(), "gpiod_request_config_new"));
        gpiod_request_config_set_consumer(requestConfig.get(), settings.consumer.c_str());
        request_.reset(gpiod_chip_request_lines(chip.get(), requestConfig.get(), lineConfig.get()));
        if (!request_) {
            const int err = errno;
            std::string holder;
            if (err == EBUSY) {
                if (LineInfoPtr info{gpiod_chip_get_line_info(chip.get(), offset)})
                    holder =
                        " (held by '" + orEmpty(gpiod_line_info_get_consumer(info.get())) + "')";
            }
            throw Error::fromErrno("cannot request " + where() + holder, err);
        }
        // The request keeps its own file descriptor; the chip is not needed after this.
        if (!output)
            events_.reset(
                checked(gpiod_edge_event_buffer_new(kEventBatch), "gpiod_edge_event_buffer_new"));
    }

    bool physical() override {
        const gpiod_line_value v = gpiod_line_request_get_value(request_.get(), address_.offset);
        if (v == GPIOD_LINE_VALUE_ERROR) throw Error::fromErrno("cannot read " + where(), errno);
        return v == GPIOD_LINE_VALUE_ACTIVE;
    }
    void setPhysical(bool value) override {
        if (gpiod_line_request_set_value(
                request_.get(), address_.offset,
                value ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE) != 0)
            throw Error::fromErrno("cannot set " + where(), errno);
    }
    int eventFd() const override {
        return events_ ? gpiod_line_request_get_fd(request_.get()) : -1;
    }
    void readEdges(std::vector<LevelSample>& out) override {
        if (!events_) return;
        // read_edge_events blocks on an empty queue, so check it first.
        while (gpiod_line_request_wait_edge_events(request_.get(), 0) > 0) {
            const int n =
                gpiod_line_request_read_edge_events(request_.get(), events_.get(), kEventBatch);
            if (n < 0) {
                if (errno == EINTR) return;
                throw Error::fromErrno("cannot read edge events of " + where(), errno);
            }
            for (int i = 0; i < n; ++i) {
                gpiod_edge_event* e =
                    gpiod_edge_event_buffer_get_event(events_.get(), static_cast<unsigned long>(i));
                out.push_back({static_cast<std::int64_t>(gpiod_edge_event_get_timestamp_ns(e)),
                               gpiod_edge_event_get_event_type(e) == GPIOD_EDGE_EVENT_RISING_EDGE});
            }
            if (n < static_cast<int>(kEventBatch)) return;
        }
    }

private:
    std::string where() const {
        return address_.chipPath + " offset " + std::to_string(address_.offset);
    }
    LineAddress address_;
    RequestPtr request_;
    EventBufferPtr events_;
};

}  // namespace

namespace backend {

std::string name() { return std::string("libgpiod ") + gpiod_api_version() + " (API v2)"; }

GpioChipInfo chipInfo(const std::string& path) {
    ChipPtr chip = openChip(path);
    ChipInfoPtr ci(checked(gpiod_chip_get_info(chip.get()), "chip info of " + path));
    GpioChipInfo info;
    info.path = path;
    info.name = orEmpty(gpiod_chip_info_get_name(ci.get()));
    info.label = orEmpty(gpiod_chip_info_get_label(ci.get()));
    const std::size_t n = gpiod_chip_info_get_num_lines(ci.get());
    info.lines.reserve(n);
    for (unsigned offset = 0; offset < n; ++offset) {
        LineInfoPtr li(checked(gpiod_chip_get_line_info(chip.get(), offset),
                               path + " offset " + std::to_string(offset)));
        GpioLineInfo l;
        l.offset = offset;
        l.name = orEmpty(gpiod_line_info_get_name(li.get()));
        l.consumer = orEmpty(gpiod_line_info_get_consumer(li.get()));
        l.used = gpiod_line_info_is_used(li.get());
        l.output = gpiod_line_info_get_direction(li.get()) == GPIOD_LINE_DIRECTION_OUTPUT;
        l.activeLow = gpiod_line_info_is_active_low(li.get());
        info.lines.push_back(std::move(l));
    }
    return info;
}

std::unique_ptr<LineRequest> request(const LineAddress& address, const RequestSettings& settings) {
    return std::make_unique<LineRequestV2>(address, settings);
}

}  // namespace backend
}  // namespace marq::hal
