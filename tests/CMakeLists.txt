include(GoogleTest)

function(drt_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE DRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

drt_test(warps_test drt_sampling)
drt_test(sampler_test drt_sampling)
drt_test(render_test drt_renderer)
drt_test(scene_test drt_renderer)
