#include "state_operations.h"

#include <utility>

namespace marq::game::detail {

net::Operation operation(net::OpKind kind, std::string xpath, std::string value) {
    net::Operation o;
    o.kind = kind;
    o.xpath = std::move(xpath);
    o.value = std::move(value);
    return o;
}

std::string xmlAttribute(const std::string& value) {
    std::string out;
    out.reserve(value.size());
    for (char c : value) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

}  // namespace marq::game::detail
