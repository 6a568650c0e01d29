# libFuzzer target (configure with CC=clang CXX=clang++ -DDELTASIM_FUZZ=ON; see scripts/fuzz).
add_executable(deltasim_fuzz_case fuzz_case.cpp case_harness.cpp)
target_link_libraries(deltasim_fuzz_case PRIVATE deltasim::deltasim)
target_compile_options(deltasim_fuzz_case PRIVATE -fsanitize=fuzzer)
target_link_options(deltasim_fuzz_case PRIVATE -fsanitize=fuzzer)
