cmake_minimum_required(VERSION 3.20)
project(impasto VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IMPASTO_BUILD_TESTS "Build the test suite" ON)
option(IMPASTO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(IMPASTO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d video videoio photo xphoto)
find_package(OpenImageIO REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# --- Shaders: GLSL -> SPIR-V at build time, embedded as C arrays. -----------------------------
# glslangValidator writes a depfile, so editing an #included .glsl rebuilds exactly its users.
# Debian 12's glslang 12 must target vulkan1.2 (vulkan1.3 output trips VUID-RuntimeSpirv-LocalSizeId-06434).
set(SHADER_SOURCES
  shaders/comp/luminance.comp
  shaders/comp/gaussian_blur.comp
  shaders/comp/sobel_tensor.comp
  shaders/comp/region_sum.comp
  shaders/comp/pyramid_base.comp
  shaders/comp/pyramid_fill.comp
  shaders/comp/pyramid_pull.comp
  shaders/comp/pyramid_push.comp
  shaders/comp/pyramid_top.comp
  shaders/gfx/stroke.vert
  shaders/gfx/stroke_core.vert
  shaders/gfx/stroke.frag
  shaders/gfx/straight_stroke.vert
  shaders/gfx/straight_stroke.frag
  shaders/gfx/flat.frag
  shaders/gfx/flat_straight.frag
  shaders/gfx/mask.frag
)
set(SHADER_OUT ${CMAKE_BINARY_DIR}/generated/shaders)
file(MAKE_DIRECTORY ${SHADER_OUT})
set(SHADER_HEADERS)
set(SHADER_INCLUDES "")
set(SHADER_ENTRIES "")
foreach(src IN LISTS SHADER_SOURCES)
  get_filename_component(base ${src} NAME)
  string(REPLACE "." "_" var ${base})
  set(out ${SHADER_OUT}/${var}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.2 -I${CMAKE_SOURCE_DIR}/shaders
            --vn spv_${var} --depfile ${out}.d -o ${out} ${CMAKE_SOURCE_DIR}/${src}
    DEPENDS ${CMAKE_SOURCE_DIR}/${src}
    DEPFILE ${out}.d
    COMMENT "glslang ${src}"
    VERBATIM)
  list(APPEND SHADER_HEADERS ${out})
  string(APPEND SHADER_INCLUDES "#include \"${var}.h\"\n")
  string(APPEND SHADER_ENTRIES "    {\"${base}\", {spv_${var}, sizeof(spv_${var}) / sizeof(uint32_t)}},\n")
endforeach()
configure_file(src/gpu/shader_registry.cpp.in ${SHADER_OUT}/shader_registry.cpp @ONLY)

# --- The library: one room per pipeline stage (see README "Code map"). ----------------------
file(GLOB IMPASTO_SOURCES CONFIGURE_DEPENDS
  src/gpu/*.cpp src/field/*.cpp src/track/*.cpp src/strokes/*.cpp src/paint/*.cpp
  src/frame/*.cpp src/io/*.cpp src/eval/*.cpp src/bench/*.cpp src/impasto/*.cpp)
add_library(impasto STATIC ${IMPASTO_SOURCES} ${SHADER_OUT}/shader_registry.cpp ${SHADER_HEADERS})
target_include_directories(impasto PUBLIC ${CMAKE_SOURCE_DIR}/src PRIVATE ${SHADER_OUT})
target_link_libraries(impasto PUBLIC Vulkan::Vulkan glm::glm ${OpenCV_LIBS}
  OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
target_include_directories(impasto SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# `VkFooInfo info{VK_STRUCTURE_TYPE_FOO}` (zero the rest) is the Vulkan idiom; -Wextra would flag each one.
set(IMPASTO_WARNINGS -Wall -Wextra -Wno-missing-field-initializers)
target_compile_options(impasto PRIVATE ${IMPASTO_WARNINGS})
target_compile_definitions(impasto PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE)

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(impasto_cli ${CLI_SOURCES})
set_target_properties(impasto_cli PROPERTIES OUTPUT_NAME impasto)
target_link_libraries(impasto_cli PRIVATE impasto CLI11::CLI11)
target_compile_options(impasto_cli PRIVATE ${IMPASTO_WARNINGS})

# libimpasto.so for host engines, the headers, CMake and pkg-config packages, the CLI: cmake --install.
include(src/impasto/package/install.cmake)

if(IMPASTO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
