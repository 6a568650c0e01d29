find_package(benchmark REQUIRED)
add_executable(deltasim_bench bench_report_pd.cpp bench_pick_and_place.cpp bench_output.cpp bench_sweep.cpp
               bench_sampled.cpp)
target_link_libraries(deltasim_bench PRIVATE deltasim::deltasim benchmark::benchmark fmt::fmt ZLIB::ZLIB deltasim_warnings)
target_compile_definitions(deltasim_bench PRIVATE DELTASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A program that prints what `deltasim --version` prints and loads the same shared libraries in
# the same order, read from deltasim once it is linked: the floor its start-up is measured against.
add_executable(deltasim_startup_baseline startup_baseline.cpp)
target_include_directories(deltasim_startup_baseline PRIVATE ${PROJECT_BINARY_DIR}/generated)
set(needed_rsp ${CMAKE_CURRENT_BINARY_DIR}/deltasim_needed.rsp)
add_custom_command(OUTPUT ${needed_rsp}
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:deltasim> -DREADELF=${CMAKE_READELF} -DOUT=${needed_rsp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/needed_libraries.cmake
  DEPENDS deltasim ${CMAKE_CURRENT_SOURCE_DIR}/needed_libraries.cmake
  COMMENT "Shared libraries of deltasim, for deltasim_startup_baseline")
add_custom_target(deltasim_needed_libraries DEPENDS ${needed_rsp})
add_dependencies(deltasim_startup_baseline deltasim_needed_libraries)
target_link_options(deltasim_startup_baseline PRIVATE "LINKER:--no-as-needed" "@${needed_rsp}")
set_property(TARGET deltasim_startup_baseline APPEND PROPERTY LINK_DEPENDS ${needed_rsp})

# docs/validation.md: Andrews' squeezer against the test set's reference (scripts/validation-figures).
add_executable(deltasim_andrews_validation andrews_validation.cpp)
target_link_libraries(deltasim_andrews_validation PRIVATE deltasim::deltasim fmt::fmt deltasim_warnings)
