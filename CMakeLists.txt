cmake_minimum_required(VERSION 3.25)
project(drt VERSION 0.1 LANGUAGES CXX)

option(DRT_NATIVE "Compile for the host ISA (-march=native)" ON)
option(DRT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DRT_BUILD_VIEWER "Build the interactive window drt-view (GLFW, OpenGL 3.3, Dear ImGui)" ON)
option(DRT_SANITIZE "Instrument with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DRT_FUZZ "Build the libFuzzer target for the scene loaders (clang only)" OFF)
option(DRT_MPI "drt-render across processes with MPI (used when MPI is found)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)
if(DRT_NATIVE)
  # On AVX-512 hosts GCC still prefers 256-bit vectors; a packet is 16 floats, one 512-bit register,
  # and its loops ran 4-11% faster with them (billiards, engine, cornell; same images). Elsewhere a no-op.
  add_compile_options(-march=native -mprefer-vector-width=512)
endif()
if(DRT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# a*b+c contracted into FMAs where the target has them: the packet loops' polynomials, dot products and
# lerps take 6-7% fewer instructions and shading ran ~6% faster (billiards, the same packets shaded with
# and without, in one process). The packet and naive twins then agree to float round-off (3e-7 of the
# mean on the engine, render_test's bound is 1e-4) rather than almost bit for bit.
# -fno-trapping-math lets the packet loops vectorise floor, conversions and selects; values are unchanged.
add_compile_options(-ffp-contract=fast -fno-math-errno -fno-trapping-math)

find_package(glm CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(embree 3.13 CONFIG REQUIRED)
# Debian 12's OpenImageIO CMake package points at /usr/include/opencv4 (not installed with it), so
# take OpenImageIO from pkg-config instead.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
if(DRT_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "MPI not found: drt-render is built without it")
  endif()
endif()
if(DRT_BUILD_VIEWER)
  find_package(glfw3 CONFIG REQUIRED)
  find_package(OpenGL REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
endif()

add_subdirectory(common)
add_subdirectory(sampling)
add_subdirectory(volumes)
add_subdirectory(renderer)
add_subdirectory(apps)

if(DRT_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
