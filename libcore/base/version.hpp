// The toolkit version (git describe at configure time), recorded by every writer in
// /h5md/creator, in provenance and by --version. Base room: io and cli both need it.
#pragma once

namespace gran {
const char* toolkit_version();
}  // namespace gran
