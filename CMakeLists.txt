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
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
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
  shaders/comp/reference_halve.comp
  shaders/comp/reference_blur.comp
  shaders/comp/harris_response.comp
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
            -I${CMAKE_SOURCE_DIR}/src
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

# --- One library per room under src/ (README "Code map"), each linking only the rooms below it. ------
# A room sees only its own headers and those of the rooms it links: its include path is a folder
# holding a link to each (build/rooms/<room>/<room> -> src/<room>), so an upward include does not
# compile. The core rooms are built position-independent with hidden visibility, for libimpasto.so;
# io, eval, bench, farm and cli are the tools around it, which link it.
# `VkFooInfo info{VK_STRUCTURE_TYPE_FOO}` (zero the rest) is the Vulkan idiom; -Wextra would flag each one.
set(IMPASTO_WARNINGS -Wall -Wextra -Wno-missing-field-initializers)
set(IMPASTO_ROOMS ${CMAKE_BINARY_DIR}/rooms)

# A folder holding links to exactly `paths` (relative to src/), for an include path.
function(impasto_room_view view)
  file(REMOVE_RECURSE ${IMPASTO_ROOMS}/${view})
  foreach(path IN LISTS ARGN)
    get_filename_component(parent ${IMPASTO_ROOMS}/${view}/${path} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/src/${path} ${IMPASTO_ROOMS}/${view}/${path} SYMBOLIC)
  endforeach()
endfunction()

# impasto_room(NAME [CORE] [SOURCES extra...] [ROOMS rooms it uses...] [LIBS packages...])
function(impasto_room name)
  cmake_parse_arguments(R "CORE" "" "SOURCES;ROOMS;LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(impasto_${name} STATIC ${sources} ${R_SOURCES})
  impasto_room_view(${name} ${name})
  target_include_directories(impasto_${name} PUBLIC ${IMPASTO_ROOMS}/${name})
  list(TRANSFORM R_ROOMS PREPEND impasto_)
  target_link_libraries(impasto_${name} PUBLIC ${R_ROOMS} ${R_LIBS})
  target_compile_options(impasto_${name} PRIVATE ${IMPASTO_WARNINGS})
  if(R_CORE)
    set_target_properties(impasto_${name} PROPERTIES
      POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
    # Vulkan only through gpu::Dispatch (gpu/dispatch.hpp): a direct call does not compile.
    target_compile_definitions(impasto_${name} PRIVATE VK_NO_PROTOTYPES)
    set_property(GLOBAL APPEND PROPERTY IMPASTO_CORE_ROOMS impasto_${name})
  endif()
endfunction()

# The public API's two leaf headers, which the rooms that move a host's images include.
impasto_room_view(public_leaf impasto/image_ref.hpp impasto/export.hpp)
add_library(impasto_public_leaf INTERFACE)
target_include_directories(impasto_public_leaf INTERFACE ${IMPASTO_ROOMS}/public_leaf)
target_link_libraries(impasto_public_leaf INTERFACE Vulkan::Vulkan)

set(CORE_OPENCV opencv_core opencv_imgproc opencv_features2d)
impasto_room(base CORE LIBS glm::glm)
target_compile_definitions(impasto_base PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE)
target_include_directories(impasto_base SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
impasto_room(gpu CORE SOURCES ${SHADER_OUT}/shader_registry.cpp ${SHADER_HEADERS}
             ROOMS base LIBS impasto_public_leaf Vulkan::Vulkan opencv_core)
target_include_directories(impasto_gpu PRIVATE ${SHADER_OUT})
impasto_room(field CORE ROOMS gpu base LIBS opencv_imgproc)
# The host field's row loops take square roots and divide where a choice keeps only some results:
# without errno, and with no trap to keep, they vectorise.
set_source_files_properties(src/field/host_tensor_field.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
impasto_room(track CORE ROOMS base LIBS ${CORE_OPENCV})
# The flows' loops take square roots; without errno to set they vectorise (nothing reads errno).
target_compile_options(impasto_track PRIVATE -fno-math-errno)
impasto_room(strokes CORE ROOMS field track base)
impasto_room(paint CORE ROOMS gpu strokes base)
# The hidden strokes' row spans take square roots and choose between values that the loop computes
# under no condition: without errno, and with no trap to keep, the loop vectorises.
set_source_files_properties(src/paint/hidden_strokes.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
impasto_room(frame CORE ROOMS paint field track strokes gpu base)
impasto_room(config CORE ROOMS base LIBS nlohmann_json::nlohmann_json)
impasto_room(impasto CORE ROOMS frame config gpu paint base)

impasto_room(io ROOMS strokes base LIBS PNG::PNG JPEG::JPEG ${CMAKE_DL_LIBS})
set_target_properties(impasto_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(impasto_io PRIVATE IMPASTO_MEDIA_MODULE="$<TARGET_FILE:impasto_media>")
# The formats that need OpenImageIO or OpenCV's FFmpeg video I/O: a module the io room loads when an
# input or output needs it (io/media_backend.hpp), so a PNG or JPEG still never loads those libraries.
file(GLOB MEDIA_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/io/media/*.cpp)
add_library(impasto_media MODULE ${MEDIA_SOURCES})
set_target_properties(impasto_media PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(impasto_media PRIVATE impasto_io opencv_imgproc opencv_videoio OpenImageIO::OpenImageIO)
target_compile_options(impasto_media PRIVATE ${IMPASTO_WARNINGS})
target_link_options(impasto_media PRIVATE -Wl,--no-undefined -Wl,--exclude-libs,ALL)
impasto_room(eval ROOMS io field strokes track base LIBS opencv_video)
set_target_properties(impasto_eval PROPERTIES POSITION_INDEPENDENT_CODE ON)  # the view module draws its debug views
impasto_room(bench ROOMS eval frame impasto config io gpu base LIBS opencv_photo opencv_xphoto)
# A film in chunks across machines: the plan (scene cuts first), the join, the work folder's job
# scripts, Slurm and the local runner.
impasto_room(farm ROOMS eval io frame base LIBS nlohmann_json::nlohmann_json)

# The edges that run the core for a program: the environment the command and the plugins read, and
# the painter the plugins drive. Position-independent, for the plugins (src/edge/*/).
impasto_room(edge ROOMS frame impasto config gpu base)
set_target_properties(impasto_edge PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

# Everything, for the command and the tests.
add_library(impasto_all INTERFACE)
add_dependencies(impasto_all impasto_media)
target_link_libraries(impasto_all INTERFACE impasto_edge impasto_farm impasto_bench impasto_eval impasto_io impasto_impasto impasto_config
  impasto_frame impasto_paint impasto_strokes impasto_track impasto_field impasto_gpu impasto_base)

# `impasto view`'s window: GLFW, Dear ImGui (Debian's static libimgui.a carries its GLFW and Vulkan
# backends, their headers under imgui/backends/) and the swapchain, in a module the command loads for
# `impasto view` alone (src/view/view_module.hpp), so that painting never loads GLFW or X11. The module
# holds its own copy of the rooms it uses, hidden.
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(IMGUI IMPORTED_TARGET imgui)
  pkg_check_modules(GLFW IMPORTED_TARGET glfw3)
endif()
impasto_room_view(view_api view/view_module.hpp)
if(IMGUI_FOUND AND GLFW_FOUND)
  file(GLOB VIEW_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/view/*.cpp)
  add_library(impasto_view MODULE ${VIEW_SOURCES})
  impasto_room_view(view view)
  target_include_directories(impasto_view PRIVATE ${IMPASTO_ROOMS}/view)
  target_include_directories(impasto_view SYSTEM PRIVATE ${IMGUI_INCLUDEDIR}/backends)
  target_link_libraries(impasto_view PRIVATE impasto_edge impasto_eval impasto_io impasto_frame impasto_config
    impasto_gpu impasto_base PkgConfig::IMGUI PkgConfig::GLFW Vulkan::Vulkan opencv_imgproc opencv_videoio)
  set_target_properties(impasto_view PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_options(impasto_view PRIVATE ${IMPASTO_WARNINGS})
  target_link_options(impasto_view PRIVATE -Wl,--no-undefined -Wl,--exclude-libs,ALL)
  install(TARGETS impasto_view LIBRARY DESTINATION lib/impasto)  # where the command looks (../lib/impasto)
else()
  message(STATUS "impasto view: off (needs pkg-config's imgui and glfw3: libimgui-dev, libglfw3-dev)")
endif()

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(impasto_cli ${CLI_SOURCES})
set_target_properties(impasto_cli PROPERTIES OUTPUT_NAME impasto)
impasto_room_view(cli cli)
target_include_directories(impasto_cli PRIVATE ${IMPASTO_ROOMS}/cli ${IMPASTO_ROOMS}/view_api)
target_link_libraries(impasto_cli PRIVATE impasto_all CLI11::CLI11)
target_compile_options(impasto_cli PRIVATE ${IMPASTO_WARNINGS})
if(TARGET impasto_view)
  add_dependencies(impasto_cli impasto_view)
  target_compile_definitions(impasto_cli PRIVATE IMPASTO_VIEW_MODULE="$<TARGET_FILE:impasto_view>")
endif()

# Plugins for other programs' video pipelines, each one module with the core inside and only its
# entry points exported (src/edge/<host>/exports.map).
function(impasto_plugin target output source)
  add_library(${target} MODULE ${source})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output} PREFIX "" ${ARGN}
    LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/edge/${target}.map)
  target_link_libraries(${target} PRIVATE impasto_edge)
  target_compile_options(${target} PRIVATE ${IMPASTO_WARNINGS})
  target_link_options(${target} PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/edge/${target}.map
    -Wl,--exclude-libs,ALL -Wl,--no-undefined)
endfunction()

find_path(FREI0R_INCLUDE_DIR frei0r.h)
if(FREI0R_INCLUDE_DIR)
  # ffmpeg -vf frei0r, MLT (Shotcut, Kdenlive): FREI0R_PATH or lib/frei0r-1 under a prefix.
  impasto_plugin(frei0r impasto src/edge/frei0r/impasto_frei0r.cpp LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/frei0r-1)
  target_include_directories(frei0r SYSTEM PRIVATE ${FREI0R_INCLUDE_DIR})
  install(TARGETS frei0r LIBRARY DESTINATION lib/frei0r-1)
endif()

if(PkgConfig_FOUND)
  pkg_check_modules(GSTREAMER_VIDEO IMPORTED_TARGET gstreamer-video-1.0)
endif()
if(GSTREAMER_VIDEO_FOUND)
  # gst-launch-1.0 ... ! impastopaint ! ...: GST_PLUGIN_PATH or lib/gstreamer-1.0 under a prefix.
  impasto_plugin(gstreamer gstimpasto src/edge/gstreamer/gstimpasto.cpp PREFIX lib
                 LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/gstreamer-1.0)
  target_link_libraries(gstreamer PRIVATE PkgConfig::GSTREAMER_VIDEO)
  install(TARGETS gstreamer LIBRARY DESTINATION lib/gstreamer-1.0)
endif()

# Any Vulkan application: VK_LAYER_IMPASTO_paint, an implicit layer (ENABLE_IMPASTO=1) whose manifest
# names the library relative to itself, so an install under any prefix works.
impasto_plugin(layer libVkLayer_impasto src/edge/layer/impasto_layer.cpp LIBRARY_OUTPUT_DIRECTORY
               ${CMAKE_BINARY_DIR}/layer/lib)
target_link_libraries(layer PRIVATE impasto_impasto)
set(IMPASTO_LAYER_LIBRARY_PATH ../../../lib/libVkLayer_impasto.so)
configure_file(src/edge/layer/VkLayer_IMPASTO_paint.json.in
               ${CMAKE_BINARY_DIR}/layer/share/vulkan/implicit_layer.d/VkLayer_IMPASTO_paint.json @ONLY)
install(TARGETS layer LIBRARY DESTINATION lib)
install(FILES ${CMAKE_BINARY_DIR}/layer/share/vulkan/implicit_layer.d/VkLayer_IMPASTO_paint.json
        DESTINATION share/vulkan/implicit_layer.d)

# libimpasto.so for host engines, the headers, CMake and pkg-config packages, the CLI: cmake --install.
include(src/impasto/package/install.cmake)

if(IMPASTO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
