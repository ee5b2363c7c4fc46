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
# Each test runs on one unbound OpenMP thread, so that `ctest -j` fills the machine with tests
# (one thread per test process: on 2 cores the suite's many small kernels gain little from a second
# thread, and bound threads of two processes would share a core). The long physics runs are labelled
# `long` and given a high COST, so that ctest starts them first. The list is read when ctest runs
# (PRE_TEST), not at build time: a CUDA build without a GPU still links.
set(GRANFLOW_TEST_ENV "OMP_NUM_THREADS=1;OMP_PROC_BIND=false")
set(GRANFLOW_LONG_TESTS
    "Tumbler.*:FlowLithostatic.*:FlowSettledBed.*:FlowFloors.*:FlowSegregation.*:FlowDamBreak.*:FlowShear.*:FlowRemixing.*:Advection.*:Extreme.*:RestartTest.*:SolverGuessTest.*:FlowViscous.*:AllSpeedLithostatic.*:AllSpeedDrum.*:KillTest.*:ShearRateLaw.*")
gtest_discover_tests(granflow_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST TEST_FILTER "${GRANFLOW_LONG_TESTS}"
                     PROPERTIES ENVIRONMENT "${GRANFLOW_TEST_ENV}" TIMEOUT 900 LABELS long COST 1000)
gtest_discover_tests(granflow_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST TEST_FILTER "-${GRANFLOW_LONG_TESTS}"
                     PROPERTIES ENVIRONMENT "${GRANFLOW_TEST_ENV}" TIMEOUT 600 LABELS short)

# Static check of the rules nvcc enforces on KOKKOS_LAMBDA and device code (docs/portability.md),
# which a g++/OpenMP build never enforces; stdlib-only Python, run by the system python3.
find_program(GRANFLOW_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(GRANFLOW_PYTHON3)
  add_test(NAME Portability.CheckerCatchesEachRule
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lint/test_check_portability.py)
  add_test(NAME Portability.SourceTreeFollowsTheDeviceLambdaRules
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_portability.py --root ${CMAKE_SOURCE_DIR})
  set_tests_properties(Portability.CheckerCatchesEachRule Portability.SourceTreeFollowsTheDeviceLambdaRules
                       PROPERTIES TIMEOUT 120 LABELS short)
endif()

# The drum's flow diagnostics (scripts/drum_flow.py) against a synthetic drum with known answers.
if(GRANFLOW_PYTHON3)
  add_test(NAME DrumFlow.DiagnosticsRecoverASyntheticDrum
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/test_drum_flow.py)
  set_tests_properties(DrumFlow.DiagnosticsRecoverASyntheticDrum PROPERTIES TIMEOUT 300 LABELS short)
  # The calibration driver (scripts/calibrate.py) against a stand-in solver with closed-form diagnostics.
  add_test(NAME Calibration.DriverRecoversKnownParametersAndResumes
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/test_calibrate.py)
  set_tests_properties(Calibration.DriverRecoversKnownParametersAndResumes PROPERTIES TIMEOUT 300 LABELS long COST 500)
  # The default drum's mass balance: granflow itself, 32x32 to t = 8 s.
  add_test(NAME DrumFlow.DefaultDrumsLayerCarriesWhatTheBedBringsUp
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/test_drum_mass_balance.py $<TARGET_FILE:granflow>)
  set_tests_properties(DrumFlow.DefaultDrumsLayerCarriesWhatTheBedBringsUp PROPERTIES
                       ENVIRONMENT "${GRANFLOW_TEST_ENV}" TIMEOUT 900 LABELS long COST 1000)
  # The default drum's surface flows (a continuous layer faster than the wall) to t = 5 s, under each
  # pressure step (two tests, so that ctest -j runs them side by side).
  foreach(step implicit explicit)
    set(name DrumFlow.DefaultDrumsSurfaceFlowsFasterThanTheWall)
    if(step STREQUAL "explicit")
      set(name ${name}UnderTheExplicitStep)
    endif()
    add_test(NAME ${name}
             COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/test_drum_surface_flows.py $<TARGET_FILE:granflow>
                     --step ${step})
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${GRANFLOW_TEST_ENV}" TIMEOUT 900 LABELS long COST 1000)
  endforeach()
endif()
