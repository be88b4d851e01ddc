find_package(GTest REQUIRED)
include(GoogleTest)

# Shared by the tests: the GPU fixture with its validation canary, and the CPU reference of the
# tensor field maths.
add_library(impasto_test_support STATIC support/gpu_test.cpp support/tensor_field_reference.cpp
            support/run_cli.cpp)
target_compile_definitions(impasto_test_support PRIVATE IMPASTO_EXE="$<TARGET_FILE:impasto_cli>")
target_include_directories(impasto_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(impasto_test_support PUBLIC impasto_all GTest::gtest opencv_imgcodecs opencv_videoio OpenImageIO::OpenImageIO)

# Not tests: the CPU bench tools, which run without a Vulkan driver for callgrind (bench/cpu_stages.sh:
# the curly CPU stages; bench/impressionist_mesh.sh: the impressionist bookkeeping). Linked as needed, so
# that they do not load libraries (imgcodecs, videoio) valgrind cannot run. A ctest runs each script small.
function(impasto_cpu_bench name tool stage)
  add_executable(${tool} ${CMAKE_SOURCE_DIR}/bench/${name}.cpp)
  target_link_libraries(${tool} PRIVATE impasto_test_support)
  target_compile_options(${tool} PRIVATE ${IMPASTO_WARNINGS})
  target_link_options(${tool} PRIVATE -Wl,--as-needed)
  add_test(NAME bench.${name} COMMAND bash ${CMAKE_SOURCE_DIR}/bench/${name}.sh ${CMAKE_BINARY_DIR} 160x120 3)
  set_tests_properties(bench.${name} PROPERTIES PASS_REGULAR_EXPRESSION "median ms over 2 frames: ${stage} [0-9.]+")
endfunction()
impasto_cpu_bench(cpu_stages impasto_cpu_stages cpu_stages)
impasto_cpu_bench(impressionist_mesh impasto_impressionist_mesh triangulation)

# bench/curly_coherence.sh's clips: a virtual camera over a photo, written as frames for paint and eval.
add_executable(impasto_known_motion_clip ${CMAKE_SOURCE_DIR}/bench/known_motion_clip.cpp)
target_link_libraries(impasto_known_motion_clip PRIVATE impasto_all)
target_compile_options(impasto_known_motion_clip PRIVATE ${IMPASTO_WARNINGS})
add_test(NAME bench.curly_coherence
         COMMAND bash ${CMAKE_SOURCE_DIR}/bench/curly_coherence.sh ${CMAKE_BINARY_DIR} 160x120 4 fruits.jpg)
set_tests_properties(bench.curly_coherence PROPERTIES ENVIRONMENT "IMPASTO_VALIDATION=1"
                     PASS_REGULAR_EXPRESSION "fruits.jpg +fast +[0-9.]+ +[0-9.]+  [a-z]")

# bench/flow_speed.sh: the core's Lucas-Kanade and dense flows against OpenCV's, side by side.
add_executable(impasto_flow_speed ${CMAKE_SOURCE_DIR}/bench/flow_speed.cpp)
target_link_libraries(impasto_flow_speed PRIVATE impasto_all opencv_imgcodecs)
target_compile_options(impasto_flow_speed PRIVATE ${IMPASTO_WARNINGS})

# bench/brushes/: the brushes the project ships for --brush-dir, and the README's swatch sheet.
add_executable(impasto_make_brushes ${CMAKE_SOURCE_DIR}/bench/make_brushes.cpp)
target_link_libraries(impasto_make_brushes PRIVATE impasto_all)
target_compile_options(impasto_make_brushes PRIVATE ${IMPASTO_WARNINGS})

# One executable per test file: impasto_test(strokes_bspline_test) builds strokes_bspline_test.cpp.
# Every test runs with Vulkan validation and synchronization validation on (IMPASTO_VALIDATION=1).
function(impasto_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE impasto_test_support GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${IMPASTO_WARNINGS})
  target_compile_definitions(${name} PRIVATE IMPASTO_EXE="$<TARGET_FILE:impasto_cli>"
                                             IMPASTO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(${name} impasto_cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "IMPASTO_VALIDATION=1" TIMEOUT 300)
endfunction()

# --- strokes (CPU stroke planning; no device needed) ---
impasto_test(strokes_bspline_test)
impasto_test(strokes_tracer_test)
impasto_test(strokes_planner_test)
impasto_test(strokes_coverage_test)
impasto_test(strokes_reshape_test)
impasto_test(strokes_parallel_tasks_test)
impasto_test(base_float_to_int_test)

# --- GPU: plumbing, tensor field, stroke pass, the whole still painting ---
impasto_test(gpu_context_test)
impasto_test(field_tensor_test)
impasto_test(field_host_tensor_test)
impasto_test(track_gpu_harris_test)
impasto_test(paint_still_test)
impasto_test(paint_raw_draw_test)
impasto_test(paint_timelapse_test)
impasto_test(paint_hidden_strokes_test)
impasto_test(frame_video_test)
impasto_test(frame_threads_test)
impasto_test(frame_impressionist_video_test)
impasto_test(frame_unseen_inputs_test)
impasto_test(frame_reference_images_test)

# --- the command line, run as a user would ---
impasto_test(cli_paint_test)
impasto_test(cli_video_test)
impasto_test(cli_determinism_test)
impasto_test(cli_faults_test)
impasto_test(cli_bad_input_test)
impasto_test(cli_brushes_test)
impasto_test(cli_depth_test)

# --- I/O, config, brushes, metrics (CPU only; no device needed) ---
impasto_test(io_image_test)
impasto_test(config_test)
impasto_test(paint_brushes_test)
impasto_test(eval_metrics_test)

# --- video coherence on the CPU: feature tracking between frames and anchor warping (no device needed) ---
impasto_test(track_features_test)
impasto_test(track_lucas_kanade_test)
impasto_test(track_dense_flow_test)
impasto_test(strokes_anchor_warp_test)

# --- a film in chunks across machines: plan, join, ranges, the local farm; and the farm on a real
# one-node Slurm cluster of its own (needs root, skipped without) ---
impasto_test(farm_test)
add_test(NAME farm.slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm_slurm_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(farm.slurm PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL ON
                     PASS_REGULAR_EXPRESSION "farm slurm: all checks passed")

# --- the README's promises ---
add_test(NAME ReadmeQuickStartMatchesCi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.sh
         ${CMAKE_SOURCE_DIR})

add_test(NAME CliLoadsOnlyWhatTheInputNeeds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_loads_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(CliLoadsOnlyWhatTheInputNeeds PROPERTIES ENVIRONMENT "IMPASTO_VALIDATION=1"
                     FAIL_REGULAR_EXPRESSION "vulkan validation")

# --- video I/O and the coherence metrics: sources, sinks, sound, temporal error, stroke stats, `impasto eval` ---
impasto_test(io_video_test)
impasto_test(eval_temporal_test)
impasto_test(eval_stroke_stats_test)
impasto_test(eval_error_causes_test)
impasto_test(cli_eval_test)

# --- impressionist strokes on the CPU (Litwinowicz 1997): perturbations, clipping, orientation, coherence ---
impasto_test(strokes_impressionist_stroke_test)
impasto_test(strokes_impressionist_clipping_test)
impasto_test(strokes_impressionist_orientation_test)
impasto_test(strokes_impressionist_coherence_test)

# --- the edges: the Vulkan layer's settings ---
impasto_test(edge_layer_config_test)
impasto_test(strokes_delaunay_mesh_test)

# --- benchmark parts ---
impasto_test(bench_parts_test)
impasto_test(cli_bench_test)
# The prepared real-GPU goal command, run short on whatever device the tests have.
add_test(NAME bench.gpu_goal COMMAND bash ${CMAKE_SOURCE_DIR}/bench/gpu_goal.sh ${CMAKE_BINARY_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/gpu_goal_out "" 1)
set_tests_properties(bench.gpu_goal PROPERTIES ENVIRONMENT IMPASTO_VALIDATION=1
                     PASS_REGULAR_EXPRESSION "GPU stages [0-9.]+ ms median .* = [0-9.]+ fps.*goal \\(>= 120 fps"
                     FAIL_REGULAR_EXPRESSION "vulkan validation")

# --- install and consume: `cmake --install` into a fresh prefix, then a host-engine build
# with find_package(impasto) and one with pkg-config, the README's embedding example, and the
# exported symbols of libimpasto.so (impasto:: only). Needs the whole build (libimpasto.so, the CLI). ---
add_test(NAME InstallAndConsume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consume_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 ${CMAKE_COMMAND} "${CMAKE_GENERATOR}" ${CMAKE_CXX_COMPILER})
set_tests_properties(InstallAndConsume PROPERTIES TIMEOUT 300)

# --- the plugins, from an install, in the programs that load them (ffmpeg, gst-launch-1.0) ---
if(TARGET frei0r)
  # A frei0r host of its own, whose times the test chooses.
  add_executable(impasto_frei0r_host support/frei0r_host.cpp)
  target_include_directories(impasto_frei0r_host SYSTEM PRIVATE ${FREI0R_INCLUDE_DIR})
  target_link_libraries(impasto_frei0r_host PRIVATE ${CMAKE_DL_LIBS})
  target_compile_options(impasto_frei0r_host PRIVATE ${IMPASTO_WARNINGS})
  add_test(NAME plugins.frei0r COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/frei0r_test.sh ${CMAKE_BINARY_DIR}
                                       ${CMAKE_COMMAND})
  set_tests_properties(plugins.frei0r PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "frei0r: all checks passed")
endif()

if(TARGET gstreamer)
  add_test(NAME plugins.gstreamer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gstreamer_test.sh ${CMAKE_BINARY_DIR}
                                          ${CMAKE_COMMAND})
  set_tests_properties(plugins.gstreamer PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "gstreamer: all checks passed")
endif()

if(TARGET layer)
  # The still scene the layer's test paints: a Vulkan application of our own on an X11 window.
  find_library(XCB_LIBRARY xcb REQUIRED)
  add_executable(impasto_still_presenter support/still_presenter.cpp)
  target_link_libraries(impasto_still_presenter PRIVATE Vulkan::Vulkan ${XCB_LIBRARY} opencv_imgcodecs opencv_imgproc
                                                        opencv_core)
  target_include_directories(impasto_still_presenter SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_options(impasto_still_presenter PRIVATE ${IMPASTO_WARNINGS})
  add_test(NAME plugins.vulkan_layer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_layer_test.sh ${CMAKE_BINARY_DIR}
                                             ${CMAKE_COMMAND})
  set_tests_properties(plugins.vulkan_layer PROPERTIES TIMEOUT 300 RUN_SERIAL ON
                       PASS_REGULAR_EXPRESSION "vulkan layer: all checks passed")
endif()

# `impasto view` under an Xvfb of its own: the painting found in a screenshot of the window, a
# parameter changed with the mouse, the look saved and painted again to the same bytes, Escape.
if(TARGET impasto_view)
  add_executable(impasto_find_image support/find_image.cpp)
  target_link_libraries(impasto_find_image PRIVATE opencv_imgcodecs opencv_imgproc opencv_core)
  target_include_directories(impasto_find_image SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_options(impasto_find_image PRIVATE ${IMPASTO_WARNINGS})
  add_test(NAME view.window COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/view_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(view.window PROPERTIES TIMEOUT 300 ENVIRONMENT "IMPASTO_VALIDATION=1"
                       PASS_REGULAR_EXPRESSION "impasto view: all checks passed")
endif()

# --- BEGIN post-process in a host engine ---
# The test is the host: tests/support/host_engine.* owns the instance, device, queue, images and its
# own validation messenger, and draws a lit cube (tests/shaders/host_object.*) over a video frame
# before impasto::PostProcess paints it. Test names are prefixed "post_process." (ctest -R post).
set(POST_SHADER_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated/host_shaders)
file(MAKE_DIRECTORY ${POST_SHADER_OUT})
set(POST_SHADER_HEADERS)
foreach(src IN ITEMS shaders/host_object.vert shaders/host_object.frag)
  get_filename_component(base ${src} NAME)
  string(REPLACE "." "_" var ${base})
  set(out ${POST_SHADER_OUT}/${var}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.2 --vn spv_${var} --depfile ${out}.d -o ${out}
            ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPFILE ${out}.d
    COMMENT "glslang tests/${src}"
    VERBATIM)
  list(APPEND POST_SHADER_HEADERS ${out})
endforeach()
add_library(impasto_host_engine STATIC support/host_engine.cpp ${POST_SHADER_HEADERS})
target_include_directories(impasto_host_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${POST_SHADER_OUT})
target_link_libraries(impasto_host_engine PUBLIC Vulkan::Vulkan glm::glm ${OpenCV_LIBS})
target_include_directories(impasto_host_engine SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_options(impasto_host_engine PRIVATE ${IMPASTO_WARNINGS})

# Linked like a real host: against libimpasto.so (only its exported API) where the build makes it.
if(TARGET impasto_shared)
  set(POST_IMPASTO_LIB impasto_shared)
else()
  set(POST_IMPASTO_LIB impasto_impasto)
endif()
add_executable(post_process_test post_process_test.cpp)
target_link_libraries(post_process_test PRIVATE ${POST_IMPASTO_LIB} impasto_host_engine GTest::gtest_main)
target_compile_options(post_process_test PRIVATE ${IMPASTO_WARNINGS})
gtest_discover_tests(post_process_test DISCOVERY_TIMEOUT 60 TEST_PREFIX "post_process."
                     PROPERTIES ENVIRONMENT "IMPASTO_VALIDATION=1" TIMEOUT 300)
# The same hosts as their users run them, with the validation layer also named in VK_INSTANCE_LAYERS:
# the loader's notice about that variable is no validation message.
add_test(NAME post_process.WithVkInstanceLayersSet
         COMMAND post_process_test
                 --gtest_filter=PostProcess.SynchronousCurlyPaintsTheHostFrame:PostProcess.PipelinedImpressionistPaintsTheHostFrame)
set_tests_properties(post_process.WithVkInstanceLayersSet PROPERTIES
                     ENVIRONMENT "IMPASTO_VALIDATION=1;VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation" TIMEOUT 300)
# --- END post-process in a host engine ---
