# libFuzzer targets (configure with CC=clang CXX=clang++ -DDELTASIM_FUZZ=ON; see scripts/fuzz).
add_executable(deltasim_fuzz_case fuzz_case.cpp case_harness.cpp)
target_link_libraries(deltasim_fuzz_case PRIVATE deltasim::deltasim)
target_compile_options(deltasim_fuzz_case PRIVATE -fsanitize=fuzzer)
target_link_options(deltasim_fuzz_case PRIVATE -fsanitize=fuzzer)

# compare on edited copies of a bundled reference run.
add_executable(deltasim_fuzz_compare fuzz_compare.cpp compare_harness.cpp run_file_edits.cpp)
target_link_libraries(deltasim_fuzz_compare PRIVATE deltasim::deltasim ${DELTASIM_HDF5_LIBRARIES})
target_compile_definitions(deltasim_fuzz_compare PRIVATE DELTASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(deltasim_fuzz_compare PRIVATE -fsanitize=fuzzer)
target_link_options(deltasim_fuzz_compare PRIVATE -fsanitize=fuzzer)
target_include_directories(deltasim_fuzz_compare PRIVATE ${PROJECT_SOURCE_DIR}/src)  # output/hdf5_visit.hpp
