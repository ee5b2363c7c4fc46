find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB GRANFLOW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(granflow_tests ${GRANFLOW_TEST_SOURCES})
target_link_libraries(granflow_tests PRIVATE granflow_core GTest::gtest)
target_compile_definitions(granflow_tests PRIVATE GRANFLOW_BINARY="$<TARGET_FILE:granflow>")
add_dependencies(granflow_tests granflow)
# Tests run on 2 OpenMP threads (Kokkos 3.4 and 4.x read OMP_NUM_THREADS alike).
gtest_discover_tests(granflow_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2;OMP_PROC_BIND=false" TIMEOUT 600)
