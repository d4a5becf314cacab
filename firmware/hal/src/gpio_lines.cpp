#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <filesystem>
#include <limits>

#include "gpio_backend.h"
#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/hal/gpio.h"

namespace marq::hal {
namespace {

bool parseUnsigned(std::string_view text, unsigned& value) {
    if (text.empty()) return false;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    return ec == std::errc() && end == text.data() + text.size();
}

std::string describeLine(const LineSpec& spec) {
    std::string where = spec.chip.empty() ? "any chip" : "chip '" + spec.chip + "'";
    if (spec.offset)
        return "line '" + spec.name + "' (" + where + ", offset " + std::to_string(*spec.offset) +
               ")";
    return "line '" + spec.name + "' (" + where + ", line name '" + spec.lineName + "')";
}

std::string chipList(const std::vector<GpioChipInfo>& chips) {
    if (chips.empty()) return "no GPIO chips in /dev";
    std::string list = "chips:";
    for (const auto& c : chips) list += " " + c.name + " '" + c.label + "'";
    return list;
}

}  // namespace

std::vector<std::string> gpioChipPaths() {
    std::vector<std::pair<unsigned, std::string>> found;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator("/dev", ec)) {
        const std::string name = entry.path().filename().string();
        unsigned number = 0;
        if (name.rfind("gpiochip", 0) == 0 &&
            parseUnsigned(std::string_view(name).substr(8), number))
            found.emplace_back(number, entry.path().string());
    }
    std::sort(found.begin(), found.end());
    std::vector<std::string> paths;
    paths.reserve(found.size());
    for (auto& f : found) paths.push_back(std::move(f.second));
    return paths;
}

std::string gpioBackendName() { return backend::name(); }

std::vector<GpioChipInfo> listGpioChips() {
    std::vector<GpioChipInfo> chips;
    for (const auto& path : gpioChipPaths()) {
        try {
            chips.push_back(backend::chipInfo(path));
        } catch (const Error& e) {
            // A chip we may not open (permissions) is skipped, not fatal for a listing.
            MARQ_LOG(Warning) << e.what();
        }
    }
    return chips;
}

LineAddress resolveLine(const LineSpec& spec) {
    if (!spec.offset && spec.lineName.empty())
        throw Error(describeLine(spec) + ": needs an offset or a line name");
    std::vector<GpioChipInfo> candidates;
    if (spec.chip.empty()) {
        candidates = listGpioChips();
    } else if (spec.chip.front() == '/') {
        candidates.push_back(backend::chipInfo(spec.chip));
    } else if (unsigned n = 0; spec.chip.rfind("gpiochip", 0) == 0 &&
                               parseUnsigned(std::string_view(spec.chip).substr(8), n)) {
        candidates.push_back(backend::chipInfo("/dev/" + spec.chip));
    } else {
        const auto chips = listGpioChips();
        for (const auto& c : chips)
            if (c.label == spec.chip) candidates.push_back(c);
        if (candidates.empty())
            throw Error(describeLine(spec) + ": no GPIO chip labelled '" + spec.chip + "' (" +
                        chipList(chips) + ")");
    }
    if (candidates.empty()) throw Error(describeLine(spec) + ": no GPIO chips in /dev");
    if (spec.offset) {
        const GpioChipInfo& chip = candidates.front();
        if (*spec.offset >= chip.lines.size())
            throw Error(describeLine(spec) + ": " + chip.name + " has only " +
                        std::to_string(chip.lines.size()) + " lines");
        return LineAddress{chip.path, *spec.offset};
    }
    for (const auto& chip : candidates) {
        for (const auto& line : chip.lines)
            if (line.name == spec.lineName) return LineAddress{chip.path, line.offset};
    }
    throw Error(describeLine(spec) + ": no line of that name (" + chipList(candidates) + ")");
}

LineSpec parseLineAddress(std::string_view text) {
    LineSpec spec;
    spec.name = std::string(text);
    const auto colon = text.rfind(':');
    if (colon == std::string_view::npos) {
        if (text.empty()) throw Error("empty GPIO line address");
        spec.lineName = std::string(text);
        return spec;
    }
    spec.chip = std::string(text.substr(0, colon));
    const std::string_view line = text.substr(colon + 1);
    if (spec.chip.empty() || line.empty())
        throw Error("GPIO line address '" + std::string(text) +
                    "' must be CHIP:OFFSET, CHIP:NAME or NAME");
    if (unsigned offset = 0; parseUnsigned(line, offset))
        spec.offset = offset;
    else
        spec.lineName = std::string(line);
    return spec;
}

std::string_view lineBiasName(LineBias bias) {
    switch (bias) {
        case LineBias::AsIs: return "as-is";
        case LineBias::Disabled: return "disabled";
        case LineBias::PullUp: return "pull-up";
        case LineBias::PullDown: return "pull-down";
    }
    return "as-is";
}

bool parseLineBias(std::string_view text, LineBias& bias) {
    for (LineBias b : {LineBias::AsIs, LineBias::Disabled, LineBias::PullUp, LineBias::PullDown}) {
        if (text == lineBiasName(b)) {
            bias = b;
            return true;
        }
    }
    return false;
}

GpioLines::GpioLines(std::vector<LineSpec> specs, const std::string& consumer)
    : specs_(std::move(specs)) {
    addresses_.reserve(specs_.size());
    requests_.reserve(specs_.size());
    debouncers_.reserve(specs_.size());
    values_.reserve(specs_.size());
    for (const LineSpec& spec : specs_) {
        const LineAddress address = resolveLine(spec);
        for (std::size_t i = 0; i < addresses_.size(); ++i) {
            if (addresses_[i] == address)
                throw Error("lines '" + specs_[i].name + "' and '" + spec.name + "' are both " +
                            address.chipPath + " offset " + std::to_string(address.offset));
        }
        RequestSettings settings;
        settings.direction = spec.direction;
        settings.bias = spec.bias;
        settings.initialPhysical = spec.safeValue != spec.activeLow;
        settings.consumer = consumer;
        std::unique_ptr<LineRequest> request;
        try {
            request = backend::request(address, settings);
        } catch (const Error& e) {
            throw Error("line '" + spec.name + "': " + e.what());
        }
        const bool level = spec.direction == LineDirection::Output
                               ? spec.safeValue
                               : request->physical() != spec.activeLow;
        addresses_.push_back(address);
        requests_.push_back(std::move(request));
        debouncers_.emplace_back(spec.debounceNs, level);
        values_.push_back(level);
        MARQ_LOG(Info) << "gpio: " << spec.name << " = " << address.chipPath << " offset "
                       << address.offset << " ("
                       << (spec.direction == LineDirection::Output ? "output" : "input")
                       << (spec.activeLow ? ", active-low" : "") << "), " << (level ? 1 : 0);
    }
}

GpioLines::~GpioLines() {
    try {
        setSafe();
    } catch (const Error& e) {
        MARQ_LOG(Error) << e.what();
    }
}

const LineAddress& GpioLines::address(std::size_t line) const { return addresses_.at(line); }

std::optional<std::size_t> GpioLines::find(std::string_view name) const {
    for (std::size_t i = 0; i < specs_.size(); ++i)
        if (specs_[i].name == name) return i;
    return std::nullopt;
}

bool GpioLines::get(std::size_t line) const {
    if (specs_.at(line).direction == LineDirection::Output) return values_[line];
    return debouncers_[line].stableLevel();
}

bool GpioLines::read(std::size_t line) {
    return requests_.at(line)->physical() != specs_[line].activeLow;
}

void GpioLines::set(std::size_t line, bool value) {
    const LineSpec& spec = specs_.at(line);
    if (spec.direction != LineDirection::Output)
        throw Error("line '" + spec.name + "' is an input; it cannot be driven");
    requests_[line]->setPhysical(value != spec.activeLow);
    values_[line] = value;
}

void GpioLines::setSafe() {
    // Every output is tried: one line the chip refuses (EIO, a chip gone
    // away) must not leave the outputs after it at an unsafe level.
    std::string failed;
    for (std::size_t i = 0; i < specs_.size(); ++i) {
        if (specs_[i].direction != LineDirection::Output) continue;
        try {
            set(i, specs_[i].safeValue);
        } catch (const Error& e) {
            failed += (failed.empty() ? "line '" : "; line '") + specs_[i].name + "': " + e.what();
        }
    }
    if (!failed.empty()) throw Error("gpio: outputs not driven to their safe state: " + failed);
}

std::vector<LineChange> GpioLines::settleAll(std::int64_t nowNs) {
    std::vector<LineChange> changes;
    for (std::size_t i = 0; i < debouncers_.size(); ++i) {
        if (auto change = debouncers_[i].settle(nowNs)) changes.push_back({i, *change});
    }
    std::sort(changes.begin(), changes.end(), [](const LineChange& a, const LineChange& b) {
        return a.change.settledNs < b.change.settledNs;
    });
    return changes;
}

std::vector<LineChange> GpioLines::wait(std::int64_t timeoutNs, std::span<const int> wakeFds) {
    const std::int64_t start = monotonicNs();
    std::vector<LineChange> changes = settleAll(start);
    if (!changes.empty()) return changes;

    std::int64_t until =
        timeoutNs < 0 ? std::numeric_limits<std::int64_t>::max() : start + timeoutNs;
    for (const auto& d : debouncers_)
        if (auto deadline = d.deadlineNs()) until = std::min(until, *deadline);

    std::vector<pollfd> fds;
    std::vector<std::size_t> lineOfFd;
    for (std::size_t i = 0; i < requests_.size(); ++i) {
        if (const int fd = requests_[i]->eventFd(); fd >= 0) {
            fds.push_back({fd, POLLIN, 0});
            lineOfFd.push_back(i);
        }
    }
    for (const int fd : wakeFds) fds.push_back({fd, POLLIN, 0});

    timespec timeout{};
    timespec* timeoutPtr = nullptr;
    if (until != std::numeric_limits<std::int64_t>::max()) {
        const std::int64_t left = std::max<std::int64_t>(until - start, 0);
        timeout.tv_sec = static_cast<time_t>(left / 1'000'000'000);
        timeout.tv_nsec = static_cast<long>(left % 1'000'000'000);
        timeoutPtr = &timeout;
    }
    const int ready = ppoll(fds.data(), fds.size(), timeoutPtr, nullptr);
    if (ready < 0) {
        if (errno == EINTR) return changes;
        throw Error::fromErrno("gpio: poll", errno);
    }
    for (std::size_t k = 0; k < lineOfFd.size(); ++k) {
        if ((fds[k].revents & POLLIN) == 0) continue;
        const std::size_t line = lineOfFd[k];
        scratch_.clear();
        requests_[line]->readEdges(scratch_);
        for (LevelSample s : scratch_) {
            s.level = s.level != specs_[line].activeLow;
            debouncers_[line].edge(s);
            ++edges_;
        }
    }
    return settleAll(monotonicNs());
}

}  // namespace marq::hal
