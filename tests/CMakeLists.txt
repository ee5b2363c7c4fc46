find_package(GTest REQUIRED)
include(GoogleTest)
# Tests of host-only code (case files, HDF5, the binary's command line) are built by the host
# compiler like the code they test; the rest links Kokkos and goes through nvcc on a CUDA build.
set(GRANFLOW_HOST_TEST_NAMES test_bad_input test_config test_io test_io_extensions)
set(GRANFLOW_HOST_TEST_SOURCES)
foreach(n ${GRANFLOW_HOST_TEST_NAMES})
  list(APPEND GRANFLOW_HOST_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${n}.cpp)
endforeach()
add_library(granflow_host_tests OBJECT ${GRANFLOW_HOST_TEST_SOURCES})
target_link_libraries(granflow_host_tests PRIVATE granflow_host GTest::gtest)
target_compile_definitions(granflow_host_tests PRIVATE GRANFLOW_BINARY="$<TARGET_FILE:granflow>")

file(GLOB GRANFLOW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM GRANFLOW_TEST_SOURCES ${GRANFLOW_HOST_TEST_SOURCES})
add_executable(granflow_tests ${GRANFLOW_TEST_SOURCES} $<TARGET_OBJECTS:granflow_host_tests>)
target_link_libraries(granflow_tests PRIVATE granflow_core GTest::gtest)
target_compile_definitions(granflow_tests PRIVATE GRANFLOW_BINARY="$<TARGET_FILE:granflow>")
add_dependencies(granflow_tests granflow)
# Tests run on 2 OpenMP threads (Kokkos 3.4 and 4.x read OMP_NUM_THREADS alike); thread binding and
# wait policy come from the caller (scripts/test.sh binds to cores unless told otherwise). The list
# is read when ctest runs (PRE_TEST), not at build time: a CUDA build without a GPU still links.
gtest_discover_tests(granflow_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST
                     PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2" TIMEOUT 600)

# Static check of the rules nvcc enforces on KOKKOS_LAMBDA and device code (docs/portability.md),
# which a g++/OpenMP build never enforces; stdlib-only Python, run by the system python3.
find_program(GRANFLOW_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(GRANFLOW_PYTHON3)
  add_test(NAME Portability.CheckerCatchesEachRule
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lint/test_check_portability.py)
  add_test(NAME Portability.SourceTreeFollowsTheDeviceLambdaRules
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_portability.py --root ${CMAKE_SOURCE_DIR})
  set_tests_properties(Portability.CheckerCatchesEachRule Portability.SourceTreeFollowsTheDeviceLambdaRules
                       PROPERTIES TIMEOUT 120)
endif()

# The drum's flow diagnostics (scripts/drum_flow.py) against a synthetic drum with known answers.
if(GRANFLOW_PYTHON3)
  add_test(NAME DrumFlow.DiagnosticsRecoverASyntheticDrum
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/test_drum_flow.py)
  set_tests_properties(DrumFlow.DiagnosticsRecoverASyntheticDrum PROPERTIES TIMEOUT 300)
  # The calibration driver (scripts/calibrate.py) against a stand-in solver with closed-form diagnostics.
  add_test(NAME Calibration.DriverRecoversKnownParametersAndResumes
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/test_calibrate.py)
  set_tests_properties(Calibration.DriverRecoversKnownParametersAndResumes PROPERTIES TIMEOUT 300)
  # The default drum's mass balance (issue 15's solver check): granflow itself, 32x32 to t = 8 s.
  add_test(NAME DrumFlow.DefaultDrumsLayerCarriesWhatTheBedBringsUp
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/test_drum_mass_balance.py $<TARGET_FILE:granflow>)
  set_tests_properties(DrumFlow.DefaultDrumsLayerCarriesWhatTheBedBringsUp PROPERTIES TIMEOUT 900)
  # The default drum's surface flows (a continuous layer faster than the wall), both pressure steps, to t = 5 s.
  add_test(NAME DrumFlow.DefaultDrumsSurfaceFlowsFasterThanTheWall
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/test_drum_surface_flows.py $<TARGET_FILE:granflow>)
  set_tests_properties(DrumFlow.DefaultDrumsSurfaceFlowsFasterThanTheWall PROPERTIES TIMEOUT 900)
endif()
