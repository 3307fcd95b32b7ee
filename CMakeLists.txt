cmake_minimum_required(VERSION 3.20)
project(tiltbox VERSION 0.1.0 LANGUAGES CXX)

# Tilting-box slope-failure DEM: an engine-neutral core (scene, packing, tilt protocol,
# failure detection, outputs) and engine adapters behind one interface.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TILTBOX_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(TILTBOX_TESTS "Build the GoogleTest suite" ON)
option(TILTBOX_FUZZ "Build the libFuzzer targets (clang; tools/fuzz)" OFF)
option(TILTBOX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (tools/test-sanitizers)" OFF)
# nlohmann/json, Eigen and GoogleTest are parsed and instantiated once per target instead of
# once per file (what it saves: docs/results-session6.md, "CI budget").
option(TILTBOX_PCH "Precompile the heavy third-party headers" ON)

find_package(box2d 2.4 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)

set(TILTBOX_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(TILTBOX_WERROR)
  list(APPEND TILTBOX_WARNINGS -Werror)
endif()

if(TILTBOX_SANITIZE)
  # Any finding aborts the test that caused it.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(TILTBOX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TILTBOX_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The third-party headers nearly every file includes, plus any a target adds (TILTBOX_PCH):
# each target precompiles them once, with its own flags.
function(tiltbox_precompile target)
  if(TILTBOX_PCH)
    target_precompile_headers(${target} PRIVATE <nlohmann/json.hpp> <Eigen/Core> <string> <vector> ${ARGN})
  endif()
endfunction()

add_subdirectory(src)
if(TILTBOX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(TILTBOX_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
