# libFuzzer targets (GRANFLOW_FUZZ=ON). They need clang:
#   CXX=clang++ CC=clang cmake -S . -B build-fuzz -DGRANFLOW_FUZZ=ON -DGRANFLOW_BUILD_TESTS=OFF \
#       -DGRANFLOW_BUILD_PERF=OFF
#   cmake --build build-fuzz --target fuzz_config
#   build-fuzz/tests/fuzz/fuzz_config -max_total_time=30 CORPUS_DIR tests/fuzz/corpus
# fuzz_config is built from the config sources alone (no Kokkos), with toml++ compiled into it
# header-only so the parser is instrumented too.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRANFLOW_FUZZ needs clang for -fsanitize=fuzzer: configure with "
                      "CXX=clang++ (or -DCMAKE_CXX_COMPILER=clang++), got ${CMAKE_CXX_COMPILER_ID}")
endif()

set(GRANFLOW_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer -g)
get_target_property(GRANFLOW_TOML_INCLUDES tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
file(GLOB GRANFLOW_CONFIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/config/*.cpp)

add_executable(fuzz_config fuzz_config.cpp ${GRANFLOW_CONFIG_SOURCES})
target_include_directories(fuzz_config PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
target_include_directories(fuzz_config SYSTEM PRIVATE ${GRANFLOW_TOML_INCLUDES})
target_compile_definitions(fuzz_config PRIVATE TOML_HEADER_ONLY=1)
target_compile_options(fuzz_config PRIVATE ${GRANFLOW_WARNINGS} ${GRANFLOW_FUZZ_FLAGS})
target_link_options(fuzz_config PRIVATE ${GRANFLOW_FUZZ_FLAGS})
