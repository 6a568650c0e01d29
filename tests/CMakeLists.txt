find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(deltasim_tests
  model/test_kinematics.cpp
  model/test_dynamics.cpp
  model/test_per_chain_geometry.cpp
  model/test_andrews.cpp
  model/test_torque_input.cpp
  model/test_trajectory_check.cpp
  model/test_actuator_state.cpp
  integrator/test_ida_integrator.cpp
  integrator/test_compiled_vector_ops.cpp
  formulation/test_formulations.cpp
  formulation/test_delta_system.cpp
  simulation/test_simulate.cpp
  simulation/test_drift.cpp
  simulation/test_inverse.cpp
  simulation/test_drives.cpp
  simulation/test_sizing.cpp
  simulation/test_payload.cpp
  simulation/test_arkode.cpp
  simulation/test_per_arm_drives.cpp
  simulation/test_run_result.cpp
  workspace/test_workspace_map.cpp
  config/test_case_file.cpp
  study/test_sweep.cpp
  study/test_size.cpp
  output/test_hdf5_writer.cpp
  compare/test_compare.cpp
  compare/test_compare_files.cpp
  cli/test_cli.cpp
  cli/test_systems.cpp
  cli/test_crash_safety.cpp
  cli/test_crash_points.cpp
  cli/test_exact_inputs.cpp
  fuzz/test_fuzz_regressions.cpp
  fuzz/test_fuzz_compare.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/case_harness.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/compare_harness.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/run_file_edits.cpp)
target_include_directories(deltasim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/fuzz
                           ${PROJECT_SOURCE_DIR}/src)  # src: internal headers under test
target_link_libraries(deltasim_tests PRIVATE deltasim::deltasim GTest::gtest_main ${DELTASIM_HDF5_LIBRARIES} ${DELTASIM_SUNDIALS_TARGETS}
                      fmt::fmt deltasim_warnings)
# Kills a process at its N-th file write (tests/cli/test_crash_points.cpp); never sanitized:
# it is preloaded into the sanitized executable.
add_library(deltasim_crash_shim MODULE support/crash_after_writes.c)
target_compile_options(deltasim_crash_shim PRIVATE -fno-sanitize=all)
target_link_options(deltasim_crash_shim PRIVATE -fno-sanitize=all)
target_link_libraries(deltasim_crash_shim PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(deltasim_tests PRIVATE
  DELTASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DELTASIM_EXE="$<TARGET_FILE:deltasim>"
  DELTASIM_CRASH_SHIM="$<TARGET_FILE:deltasim_crash_shim>")
add_dependencies(deltasim_tests deltasim deltasim_crash_shim)
gtest_discover_tests(deltasim_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The plotting script on a fresh run: images exist and are not blank.
add_test(NAME postprocess_plot_run
         COMMAND ${CMAKE_COMMAND} -E env PYTHONDONTWRITEBYTECODE=1
                 /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/postprocess/test_plot_run.py
                 $<TARGET_FILE:deltasim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plot_run)

# The workspace plots on a small map: images exist and are not blank.
add_test(NAME postprocess_plot_workspace
         COMMAND ${CMAKE_COMMAND} -E env PYTHONDONTWRITEBYTECODE=1
                 /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/postprocess/test_plot_workspace.py
                 $<TARGET_FILE:deltasim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plot_workspace)

# Includes point down the layers (model -> formulation -> integrator -> simulation -> output).
add_test(NAME layering COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.sh ${PROJECT_SOURCE_DIR})

# A study under mpirun (rank 0 hands out the points), where MPI is built; not under the sanitizers
# (OpenMPI's own allocations at exit are reported as leaks).
find_program(DELTASIM_MPIRUN mpirun)
if(DELTASIM_MPI_BUILT AND DELTASIM_MPIRUN AND NOT DELTASIM_SANITIZE)
  add_test(NAME mpi_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/study/mpi_sweep.sh $<TARGET_FILE:deltasim> ${PROJECT_SOURCE_DIR}
                                  ${CMAKE_CURRENT_BINARY_DIR}/mpi_sweep)
  set_tests_properties(mpi_sweep PROPERTIES TIMEOUT 600)
endif()

# The Python module against the CLI (pytest, Debian's python3-pytest), where the module is built.
if(DELTASIM_PYTHON_BUILT)
  add_test(NAME python_module
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
                   DELTASIM_EXE=$<TARGET_FILE:deltasim> DELTASIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                   ${DELTASIM_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES TIMEOUT 300)
endif()

# The exported CMake package works for a downstream project (not in sanitizer builds: the
# consumer is built without the sanitizer runtime).
if(NOT DELTASIM_SANITIZE)
add_test(NAME package_consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/package_consumer)
set_tests_properties(package_consumer PROPERTIES TIMEOUT 300)
endif()

# Regression: each reference run in tests/reference/manifest.txt is re-run and tube-compared.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/reference/manifest.txt manifest_lines REGEX "^[^#].*[|]")
# Re-configure when the manifest changes, so a new reference becomes a test.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reference/manifest.txt)
foreach(line IN LISTS manifest_lines)
  string(REPLACE "|" ";" fields "${line}")
  list(GET fields 0 ref_name)
  list(GET fields 1 ref_case)
  list(GET fields 2 ref_overrides)
  string(STRIP "${ref_name}" ref_name)
  string(STRIP "${ref_case}" ref_case)
  string(STRIP "${ref_overrides}" ref_overrides)
  separate_arguments(ref_overrides UNIX_COMMAND "${ref_overrides}")
  add_test(NAME reference_${ref_name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reference/run_and_compare.sh $<TARGET_FILE:deltasim>
                   ${PROJECT_SOURCE_DIR}/${ref_case} ${CMAKE_CURRENT_SOURCE_DIR}/reference/${ref_name}.h5
                   ${CMAKE_CURRENT_BINARY_DIR}/reference_${ref_name}.h5 ${ref_overrides})
endforeach()
