add_library(drt_sampling STATIC warps.cpp sampler.cpp sudoku.cpp patterns.cpp registry.cpp pattern_sampler.cpp zsobol.cpp distribution.cpp microfacet.cpp)
target_include_directories(drt_sampling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drt_sampling PUBLIC drt_common glm::glm)
