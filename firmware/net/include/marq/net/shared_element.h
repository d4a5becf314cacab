#pragma once
/// \file
/// Typed proxies bound to an element of the shared state (thesis 5.6, "C++
/// Shared Memory API"), as plain C++ templates: no macros, no IDL compiler.
///
///     struct BossEnemy : marq::net::SharedElement {
///         explicit BossEnemy(StateClient& c) : SharedElement(c, "/MyApp/Boss") {}
///         SharedAttribute<std::string> name{*this, "name"};
///         SharedAttribute<int> healthpoints{*this, "healthpoints"};
///         SharedAttribute<bool> active{*this, "active"};
///     };
///     BossEnemy boss(client);
///     boss.healthpoints = 100;              // sent at once, never blocks
///     int hp = boss.healthpoints;           // the local replica, kept current by a watch
///
/// Reads come from the client's replica (an asynchronous watch per
/// attribute), so they work offline with the last known value; writes are
/// queued while the server is unreachable. Values are converted by
/// AttributeCodec<T>, which you may specialise for your own types.

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "marq/base/error.h"
#include "marq/net/state_client.h"

namespace marq::net {

template <typename T, typename Enable = void>
struct AttributeCodec;

template <>
struct AttributeCodec<std::string> {
    static std::string encode(const std::string& v) { return v; }
    static std::string decode(std::string_view text) { return std::string(text); }
};

template <>
struct AttributeCodec<bool> {
    static std::string encode(bool v) { return v ? "true" : "false"; }
    static bool decode(std::string_view text) {
        if (text == "true" || text == "1") return true;
        if (text == "false" || text == "0") return false;
        throw Error("shared attribute: '" + std::string(text) + "' is not a boolean (true/false)");
    }
};

template <typename T>
struct AttributeCodec<T, std::enable_if_t<std::is_arithmetic_v<T> && !std::is_same_v<T, bool>>> {
    static std::string encode(T v) {
        char buffer[64];
        const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
        return std::string(buffer, end);
    }
    static T decode(std::string_view text) {
        T v{};
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size())
            throw Error("shared attribute: '" + std::string(text) +
                        "' is not a number of the attribute's type");
        return v;
    }
};

/// An element of the shared state seen through one client.
class SharedElement {
public:
    SharedElement(StateClient& client, std::string xpath)
        : client_(client), xpath_(std::move(xpath)) {}
    SharedElement(const SharedElement&) = delete;
    SharedElement& operator=(const SharedElement&) = delete;
    StateClient& client() const { return client_; }
    const std::string& xpath() const { return xpath_; }

private:
    StateClient& client_;
    std::string xpath_;
};

template <typename T>
class SharedAttribute {
public:
    /// Watches the attribute (blocking, once); throws marq::Error if the
    /// server refuses the watch.
    SharedAttribute(SharedElement& element, std::string name)
        : element_(element), xpath_(element.xpath() + "/@" + name) {
        element_.client().watch(xpath_, WatchMode::Async, {});
    }
    ~SharedAttribute() = default;
    SharedAttribute(const SharedAttribute&) = delete;
    SharedAttribute& operator=(const SharedAttribute&) = delete;

    /// The last value seen; throws marq::Error when the attribute does not
    /// exist (or was never seen).
    T get() const {
        const auto values = element_.client().replica(xpath_);
        if (!values || values->empty())
            throw Error("shared attribute " + xpath_ + ": no value (the attribute does not exist)");
        return AttributeCodec<T>::decode(values->front());
    }
    operator T() const {
        return get();
    }  // NOLINT(google-explicit-constructor): reads like a member

    /// Sends the update without waiting (see StateClient::send).
    SharedAttribute& operator=(const T& value) {
        element_.client().send(
            StateRequest().updateAttribute(xpath_, AttributeCodec<T>::encode(value)));
        return *this;
    }
    const std::string& xpath() const { return xpath_; }

private:
    SharedElement& element_;
    std::string xpath_;
};

}  // namespace marq::net
