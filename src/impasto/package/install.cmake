# Impasto for a host engine (README "Use it from your engine"): `cmake --install` puts the public
# headers, libimpasto.so, a CMake package (find_package(impasto) -> impasto::impasto) and impasto.pc
# under the prefix, and the impasto command in bin/.
#
# The core rooms (CMakeLists.txt: impasto_room ... CORE) are static libraries compiled
# position-independent with hidden visibility; the installed library is a shared one made of their
# object files. Only what the public headers mark IMPASTO_API (src/impasto/export.hpp) has default
# visibility, and a version script exports nothing but impasto:: symbols: no OpenCV, standard library
# or other template instantiations are re-exported. Its dependencies (OpenCV's core, imgproc,
# features2d and video) are linked privately; its interface is the installed headers and Vulkan. The
# tools' rooms (io, eval, bench, cli) and what they need (OpenImageIO, video and image codecs) are
# not in it.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The public API: these headers only, installed to include/impasto/. They include nothing of src/.
set(IMPASTO_PUBLIC_HEADERS
  src/impasto/impasto.hpp
  src/impasto/post_process.hpp
  src/impasto/image_ref.hpp
  src/impasto/export.hpp)

get_property(IMPASTO_CORE_ROOMS GLOBAL PROPERTY IMPASTO_CORE_ROOMS)
set(IMPASTO_CORE_OBJECTS)
foreach(room IN LISTS IMPASTO_CORE_ROOMS)
  list(APPEND IMPASTO_CORE_OBJECTS $<TARGET_OBJECTS:${room}>)
endforeach()
add_library(impasto_shared SHARED ${IMPASTO_CORE_OBJECTS})
add_library(impasto::impasto ALIAS impasto_shared)
# 0.x: every minor version may change the ABI, so the soname carries it (libimpasto.so.0.1).
set_target_properties(impasto_shared PROPERTIES
  OUTPUT_NAME impasto
  EXPORT_NAME impasto
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  LINK_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/impasto.map)
target_include_directories(impasto_shared INTERFACE
  $<BUILD_INTERFACE:${IMPASTO_ROOMS}/impasto> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(impasto_shared PUBLIC Vulkan::Vulkan)
# The objects' own dependencies, private: the archives themselves add nothing, every member is
# already in the link as an object.
target_link_libraries(impasto_shared PRIVATE $<BUILD_INTERFACE:impasto_impasto>)
target_link_options(impasto_shared PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_LIST_DIR}/impasto.map -Wl,--exclude-libs,ALL -Wl,--no-undefined)

install(TARGETS impasto_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Where the command looks for the modules it loads when an input needs them (io/module_loader.hpp).
install(TARGETS impasto_media LIBRARY DESTINATION lib/impasto)
install(TARGETS impasto_shared EXPORT impastoTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${IMPASTO_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/impasto)

# The CMake package: relocatable, so `cmake --install build --prefix anywhere` works.
set(IMPASTO_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/impasto)
install(EXPORT impastoTargets NAMESPACE impasto:: DESTINATION ${IMPASTO_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/impastoConfig.cmake.in
  ${CMAKE_BINARY_DIR}/impastoConfig.cmake INSTALL_DESTINATION ${IMPASTO_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/impastoConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/impastoConfig.cmake ${CMAKE_BINARY_DIR}/impastoConfigVersion.cmake
  DESTINATION ${IMPASTO_CMAKE_DIR})

# pkg-config: also relocatable, its prefix is found from the .pc file's own place.
file(RELATIVE_PATH IMPASTO_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" IMPASTO_PC_TO_PREFIX "${IMPASTO_PC_TO_PREFIX}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/impasto.pc.in ${CMAKE_BINARY_DIR}/impasto.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/impasto.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
