# Tests of bpm2d_render. Visual regression tests carry the label "visual" (ctest -L visual);
# goldens live in captures/golden/ and are only rewritten with BPM2D_UPDATE_GOLDENS=1.
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(RENDER_TEST_AV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
include(GoogleTest)

get_filename_component(BPM2D_GOLDEN_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../captures/golden"
                       ABSOLUTE)

add_library(bpm2d_render_testsupport STATIC golden.cpp synthetic.cpp)
target_link_libraries(bpm2d_render_testsupport PUBLIC bpm2d_render)
target_include_directories(bpm2d_render_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

function(bpm2d_render_test name)
  add_executable(${name} ${ARGN} test_main.cpp)
  target_link_libraries(${name} PRIVATE bpm2d_render_testsupport GTest::gtest)
  target_compile_definitions(${name} PRIVATE
    BPM2D_GOLDEN_DIR="${BPM2D_GOLDEN_DIR}"
    BPM2D_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endfunction()

bpm2d_render_test(render_tests render_test.cpp)
target_link_libraries(render_tests PRIVATE PkgConfig::RENDER_TEST_AV)
gtest_discover_tests(render_tests TEST_PREFIX "render." DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS "render")

bpm2d_render_test(render_visual_tests render_visual_test.cpp)
gtest_discover_tests(render_visual_tests TEST_PREFIX "render." DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS visual)

# Benchmark: a target, not a test (it measures, it does not check).
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE bpm2d_render_testsupport)
