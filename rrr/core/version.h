// rrr/core/version: the library version, from the CMake project version.
#pragma once

namespace rrr {
const char* Version();
}  // namespace rrr
