cmake_minimum_required(VERSION 3.25)
project(spreadlab VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SPREADLAB_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SPREADLAB_RENDER "Build the OpenGL renderer, window and headless mode" ON)
option(SPREADLAB_TESTS "Build the tests" ON)

add_compile_options(-Wall -Wextra)
# Results must be bit-identical across thread counts and machines of one kind: no fast-math,
# no FMA contraction that could differ between vectorised and scalar paths.
add_compile_options(-ffp-contract=off)
# GCC's -Wpsabi notes that a 64-byte vector passed by value between functions compiled for
# different targets has another ABI; the contacts' vector lanes (engine/contact/kernels_lanes.h)
# are always inlined, so no such vector crosses a call.
add_compile_options(-Wno-psabi)
if(SPREADLAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(PkgConfig REQUIRED)

# Shared source root: includes are written as "engine/core/model.h", "render/...".
set(SPREADLAB_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(engine)
if(SPREADLAB_RENDER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
add_subdirectory(app)
add_subdirectory(bench)

if(SPREADLAB_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
