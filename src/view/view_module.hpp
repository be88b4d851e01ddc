// The boundary between the impasto command and libimpasto_view.so, the module that holds the window
// (GLFW, Dear ImGui, the swapchain): the command loads it only for `impasto view`, so painting never
// loads the window system's libraries. Plain data only, since the module carries its own copy of the
// core and no C++ object (or exception) of one copy may reach the other.
#pragma once

#include <cstdint>

namespace impasto::view {

struct ViewRequest {
    const char* input = "";       // a still, a clip, or a V4L2 camera (/dev/videoN)
    int width = 0, height = 0;    // the painting's size; 0 = the input's
    const char* paramsJson = "";  // the resolved parameters, in the --config format (config/config.hpp)
    const char* presetName = "";  // the preset they came from, selected in the panel
    const char* device = "";      // --device
    int frames = 0;               // quit (exit 0) after painting this many frames; 0 = until Escape
    bool printFps = false;        // one line with the frames per second on exit
};

// The module's one exported symbol; the version in its name changes with ViewRequest. Returns the
// exit code, having written any error as one line on stderr.
#define IMPASTO_VIEW_ENTRY "impasto_view_run_v1"
using ViewEntry = int (*)(const ViewRequest* request);

}  // namespace impasto::view
