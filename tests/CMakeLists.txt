find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file: impasto_test(strokes_bspline_test) builds strokes_bspline_test.cpp.
function(impasto_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE impasto GTest::gtest_main)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# --- strokes (CPU stroke planning; no device needed) ---
impasto_test(strokes_bspline_test)
impasto_test(strokes_tracer_test)
impasto_test(strokes_planner_test)
