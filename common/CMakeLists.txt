# What every library shares: the project's error type (header only).
add_library(drt_common INTERFACE)
target_include_directories(drt_common INTERFACE ${PROJECT_SOURCE_DIR})
