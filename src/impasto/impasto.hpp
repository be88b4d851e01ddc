// Impasto's public API, for a host engine (installed as <impasto/impasto.hpp>): everything an
// integration includes. It depends on the Vulkan headers only.
#pragma once

#include "impasto/post_process.hpp"  // IWYU pragma: export
