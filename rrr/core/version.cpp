#include "rrr/core/version.h"

namespace rrr {
const char* Version() { return RRR_VERSION_STRING; }
}  // namespace rrr
