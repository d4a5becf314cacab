#pragma once
// Private to firmware/game: the small builders the game server and the
// state vocabulary share to write into the shared state.

#include <string>

#include "marq/net/operation.h"

namespace marq::game::detail {

/// One state operation: `kind` on `xpath`, with `value` where it takes one.
net::Operation operation(net::OpKind kind, std::string xpath, std::string value = {});

/// `value` escaped for a double-quoted XML attribute (&, < and ").
std::string xmlAttribute(const std::string& value);

}  // namespace marq::game::detail
