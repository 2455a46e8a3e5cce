add_library(drt_volumes STATIC volume.cpp sky.cpp)
target_include_directories(drt_volumes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drt_volumes PUBLIC drt_sampling glm::glm)
