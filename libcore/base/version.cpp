#include "base/version.hpp"

#ifndef GRAN_VERSION
#define GRAN_VERSION "unknown"
#endif

namespace gran {
const char* toolkit_version() { return GRAN_VERSION; }
}  // namespace gran
