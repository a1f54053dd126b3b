// rrr/core/enum_names: the name of an enum value, for enums whose names come as a list in
// enumerator order (the *Names() functions; EnumFromName in rrr/core/options.h is the inverse).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace rrr {

template <typename E>
const std::string& EnumName(E value, const std::vector<std::string>& names) {
  return names.at(static_cast<std::size_t>(value));
}

}  // namespace rrr
