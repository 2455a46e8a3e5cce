add_library(drt_apps_common STATIC options.cpp)
target_include_directories(drt_apps_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drt_apps_common PUBLIC drt_renderer CLI11::CLI11 nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

add_executable(drt-render drt_render.cpp)
target_link_libraries(drt-render PRIVATE drt_apps_common)
if(DRT_MPI AND MPI_CXX_FOUND)
  target_link_libraries(drt-render PRIVATE MPI::MPI_CXX)
  target_compile_definitions(drt-render PRIVATE DRT_WITH_MPI=1)
endif()

add_executable(drt-bench drt_bench.cpp)
target_link_libraries(drt-bench PRIVATE drt_apps_common)

add_executable(drt-stats drt_stats.cpp)
target_link_libraries(drt-stats PRIVATE drt_apps_common)

add_executable(drt-error drt_error.cpp)
target_link_libraries(drt-error PRIVATE drt_apps_common)

if(DRT_BUILD_VIEWER)
  add_executable(drt-view drt_view.cpp view/render_loop.cpp view/window.cpp view/panel.cpp view/input_script.cpp
                          view/camera_moves.cpp view/view_bench.cpp)
  target_link_libraries(drt-view PRIVATE drt_apps_common glfw OpenGL::GL PkgConfig::IMGUI)
endif()
