// The modules the command loads only when an input needs them (the media module, the window): found
// beside the running executable, in ../lib/impasto/ under it (an installed tree), or where this build
// made them.
#pragma once

#include <string>

namespace impasto {

// dlopens the first `fileName` of those places that loads and returns its symbol `entry`. An Error
// "cannot load <what>: <what each place said>" when none does.
void* loadModuleEntry(const std::string& fileName, const char* entry, const std::string& buildPath,
                      const std::string& what);

}  // namespace impasto
