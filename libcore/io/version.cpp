// The toolkit version (git describe at configure time), recorded by every writer in
// /h5md/creator and in provenance. Declared in cli/runner.hpp; defined here because io needs it.
#include "cli/runner.hpp"

#ifndef GRAN_VERSION
#define GRAN_VERSION "unknown"
#endif

namespace gran::cli {
const char* toolkit_version() { return GRAN_VERSION; }
}  // namespace gran::cli
