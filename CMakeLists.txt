cmake_minimum_required(VERSION 3.18)
project(granflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17 CACHE STRING "C++ standard (17; the code also compiles as 20)")
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(GRANFLOW_WERROR "Treat warnings as errors" OFF)
option(GRANFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRANFLOW_BUILD_PERF "Build the Google Benchmark suite" ON)
option(GRANFLOW_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GRANFLOW_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang: CXX=clang++)" OFF)

# Kokkos: the project's own build (.deps/kokkos-install, made by scripts/setup.sh) unless the user
# passes -DKokkos_ROOT=... for another install (3.4.1 and 4.6 checked; e.g. with CUDA or HIP).
# CMAKE_CXX_COMPILER stays the host compiler: for a CUDA Kokkos, Kokkos' compiler launcher sends
# only the targets that link Kokkos::kokkos to nvcc_wrapper (README, "Threads, and building for a GPU").
if(NOT Kokkos_ROOT AND NOT DEFINED ENV{Kokkos_ROOT} AND EXISTS "${CMAKE_SOURCE_DIR}/.deps/kokkos-install")
  set(Kokkos_ROOT "${CMAKE_SOURCE_DIR}/.deps/kokkos-install")
endif()
find_package(Kokkos 3.4 REQUIRED)
message(STATUS "granflow: Kokkos ${Kokkos_VERSION}, devices: ${Kokkos_DEVICES}")
if(NOT "OPENMP" IN_LIST Kokkos_DEVICES AND NOT "CUDA" IN_LIST Kokkos_DEVICES AND NOT "HIP" IN_LIST Kokkos_DEVICES)
  message(WARNING "granflow: this Kokkos has no parallel backend (devices: ${Kokkos_DEVICES}); runs will be serial")
endif()

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

set(GRANFLOW_WARNINGS -Wall -Wextra)
if(GRANFLOW_WERROR)
  list(APPEND GRANFLOW_WARNINGS -Werror)
endif()

add_library(granflow_options INTERFACE)
target_compile_options(granflow_options INTERFACE $<$<COMPILE_LANGUAGE:CXX>:${GRANFLOW_WARNINGS}>)
target_include_directories(granflow_options INTERFACE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
if(GRANFLOW_SANITIZE)
  target_compile_options(granflow_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(granflow_options INTERFACE -fsanitize=address,undefined)
endif()

# Host-only code (case files, TOML, HDF5 glue): no Kokkos, so the host compiler builds it even when
# the rest goes through nvcc (toml++ does not compile under nvcc).
file(GLOB GRANFLOW_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/config/*.cpp ${CMAKE_SOURCE_DIR}/src/io/*.cpp
     ${CMAKE_SOURCE_DIR}/src/core/stop_request.cpp)
add_library(granflow_host STATIC ${GRANFLOW_HOST_SOURCES})
target_link_libraries(granflow_host PUBLIC granflow_options tomlplusplus::tomlplusplus ${HDF5_C_LIBRARIES})
target_include_directories(granflow_host SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(granflow_host PUBLIC GRANFLOW_VERSION="${PROJECT_VERSION}"
                           GRANFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Everything that launches kernels.
file(GLOB_RECURSE GRANFLOW_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM GRANFLOW_SOURCES ${CMAKE_SOURCE_DIR}/src/main.cpp ${GRANFLOW_HOST_SOURCES})
add_library(granflow_core STATIC ${GRANFLOW_SOURCES})
target_link_libraries(granflow_core PUBLIC granflow_host Kokkos::kokkos CLI11::CLI11)

add_executable(granflow src/main.cpp)
target_link_libraries(granflow PRIVATE granflow_core)

if(GRANFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRANFLOW_BUILD_PERF)
  add_subdirectory(perf)
endif()
if(GRANFLOW_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
