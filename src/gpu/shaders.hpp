// SPIR-V compiled from shaders/ at build time and embedded in the binary.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace impasto::gpu {

// The SPIR-V words of a shader by its file name, e.g. "sobel_tensor.comp".
std::span<const uint32_t> shaderCode(std::string_view name);

}  // namespace impasto::gpu
