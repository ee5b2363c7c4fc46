# libFuzzer targets (GRANFLOW_FUZZ=ON). They need clang:
#   CXX=clang++ CC=clang cmake -S . -B build-fuzz -DGRANFLOW_FUZZ=ON -DGRANFLOW_BUILD_TESTS=OFF \
#       -DGRANFLOW_BUILD_PERF=OFF
#   cmake --build build-fuzz --target fuzz_config
#   build-fuzz/tests/fuzz/fuzz_config -max_total_time=30 CORPUS_DIR tests/fuzz/corpus
# or, as CI does (scripts/test.sh), the bounded CTest run below: cd build-fuzz && ctest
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

# A bounded fuzzing session as a test: new inputs go to the build folder's corpus (the seeds in
# the source tree stay as they are), findings to artifacts/; any crash, hang (> 5 s for one input),
# leak or sanitizer report makes libFuzzer exit non-zero and the test fail.
set(GRANFLOW_FUZZ_SECONDS 60 CACHE STRING "Length of the fuzz_config CTest session [s]")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
add_test(NAME fuzz_config_bounded
         COMMAND fuzz_config -max_total_time=${GRANFLOW_FUZZ_SECONDS} -timeout=5 -rss_limit_mb=2048
                 -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/
                 ${CMAKE_CURRENT_BINARY_DIR}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(fuzz_config_bounded PROPERTIES TIMEOUT 900)
