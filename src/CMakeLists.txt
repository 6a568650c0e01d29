# The library's code is compiled once, position-independent, and linked twice: into the static
# libdeltasim (with HDF5 and SUNDIALS linked statically, for the CLI's start-up time) and into
# the Python module (Debian's static HDF5 is not position-independent, so the module takes the
# shared one).
add_library(deltasim_objects OBJECT
  config/case_file.cpp
  config/case_overrides.cpp
  config/system_case_file.cpp
  config/case_section.cpp
  config/case_schema_robot.cpp
  config/case_schema_drive.cpp
  config/case_schema_catalog.cpp
  config/case_schema_input.cpp
  config/case_schema_solver.cpp
  config/case_schema_trajectory.cpp
  config/case_schema_run.cpp
  config/torque_table.cpp
  config/catalog.cpp
  ${PROJECT_BINARY_DIR}/generated/bundled_catalogs.cpp
  config/case_validation.cpp
  config/toml_bounds.cpp
  model/robot_config.cpp
  model/actuation_config.cpp
  model/model.cpp
  model/andrews.cpp
  model/bundled_systems.cpp
  model/derivative_check.cpp
  model/delta_system.cpp
  model/kinematics.cpp
  model/dynamics.cpp
  model/statics.cpp
  model/torque_input.cpp
  model/drive.cpp
  model/drive_checks.cpp
  model/initial_pose.cpp
  model/drive_system.cpp
  model/drive_signals.cpp
  model/drive_reference.cpp
  model/drive_loops.cpp
  model/drive_motor.cpp
  model/drive_thermal.cpp
  model/drive_state.cpp
  model/safety.cpp
  model/reach.cpp
  model/segment_clearance.cpp
  model/trajectory.cpp
  model/inverse_dynamics.cpp
  formulation/solver_config.cpp
  formulation/sparsity.cpp
  formulation/residual_blocks.cpp
  formulation/index1.cpp
  formulation/system_formulation.cpp
  formulation/ggl.cpp
  formulation/minimal.cpp
  formulation/make_formulation.cpp
  formulation/initial_state.cpp
  integrator/ida_integrator.cpp
  integrator/arkode_integrator.cpp
  integrator/make_integrator.cpp
  integrator/compiled_vector_ops.cpp
  simulation/case.cpp
  simulation/simulate.cpp
  simulation/simulate_system.cpp
  simulation/case_warnings.cpp
  simulation/sample_layout.cpp
  simulation/run_result.cpp
  simulation/run_record.cpp
  simulation/run_metrics.cpp
  output/replacing_file.cpp
  output/journaling_driver.cpp
  output/recover.cpp
  output/hdf5_handle.cpp
  output/hdf5_attributes.cpp
  output/hdf5_file.cpp
  output/hdf5_tables.cpp
  output/hdf5_writer.cpp
  output/drift_table.cpp
  output/system_run_file.cpp
  output/study_table.cpp
  output/workspace_file.cpp
  compare/tube.cpp
  compare/read_run.cpp
  compare/compare_options.cpp
  compare/compare_runs.cpp
  app/commands.cpp
  analysis/robot_report.cpp
  analysis/drift_study.cpp
  analysis/system_drift_study.cpp
  analysis/inverse_run.cpp
  analysis/workspace_map.cpp
  study/study_file.cpp
  study/design.cpp
  study/study_points.cpp
  study/study_output.cpp
  study/sweep.cpp
  study/study_merge.cpp
  study/ranking.cpp
  study/size.cpp)
set_target_properties(deltasim_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(deltasim_objects PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(deltasim_objects SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(deltasim_objects PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(deltasim_objects
  PUBLIC Eigen3::Eigen
  PRIVATE ${DELTASIM_SUNDIALS_TARGETS}
          tomlplusplus::tomlplusplus fmt::fmt $<BUILD_INTERFACE:deltasim_warnings>)
target_compile_features(deltasim_objects PUBLIC cxx_std_20)

add_library(deltasim_lib STATIC $<TARGET_OBJECTS:deltasim_objects>)
add_library(deltasim::deltasim ALIAS deltasim_lib)
set_target_properties(deltasim_lib PROPERTIES OUTPUT_NAME deltasim EXPORT_NAME deltasim POSITION_INDEPENDENT_CODE ON)
target_include_directories(deltasim_lib PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(deltasim_lib
  PUBLIC Eigen3::Eigen
  PRIVATE ${DELTASIM_SUNDIALS_TARGETS}
          ${DELTASIM_HDF5_LIBRARIES} tomlplusplus::tomlplusplus fmt::fmt)
target_compile_features(deltasim_lib PUBLIC cxx_std_20)

add_executable(deltasim cli/main.cpp study/mpi_sweep.cpp cli/summary_json.cpp)
target_link_libraries(deltasim PRIVATE ${CMAKE_DL_LIBS})
# MPI for `mpirun -n R deltasim sweep` (Debian's OpenMPI), when found: a plugin the executable
# loads only under mpirun, so that no other command pays for MPI's libraries at start-up.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  message(STATUS "deltasim: MPI sweeps (plugin libdeltasim_mpi)")
  add_library(deltasim_mpi MODULE study/mpi_plugin.cpp)
  set_target_properties(deltasim_mpi PROPERTIES PREFIX "lib" OUTPUT_NAME deltasim_mpi
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_link_libraries(deltasim_mpi PRIVATE MPI::MPI_CXX deltasim_warnings)
  add_dependencies(deltasim deltasim_mpi)
  install(TARGETS deltasim_mpi LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/deltasim)
  set(DELTASIM_MPI_BUILT ON PARENT_SCOPE)
else()
  message(STATUS "deltasim: MPI not found (libopenmpi-dev): sweeps run in threads only")
  set(DELTASIM_MPI_BUILT OFF PARENT_SCOPE)
endif()
set_target_properties(deltasim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                      DELTASIM_STATIC_LINK ON)  # cmake/static_deps.cmake
target_link_libraries(deltasim PRIVATE deltasim_lib CLI11::CLI11 fmt::fmt deltasim_warnings)
target_link_options(deltasim PRIVATE -Wl,--as-needed)  # drop HDF5's unused extra libraries
# libstdc++ first among the shared libraries: the dynamic linker looks each symbol up library by
# library in this order, and most lookups at start-up (the C++ libraries' own) end in libstdc++
# (a sixth of the instructions of `deltasim --version`, docs/bench/startup.md).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_link_options(deltasim PRIVATE "LINKER:--push-state,--no-as-needed" -lstdc++ "LINKER:--pop-state")
endif()

install(TARGETS deltasim_lib EXPORT deltasimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS deltasim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
