find_package(benchmark REQUIRED)
add_executable(deltasim_bench bench_report_pd.cpp bench_pick_and_place.cpp bench_output.cpp bench_sweep.cpp
               bench_sampled.cpp)
target_link_libraries(deltasim_bench PRIVATE deltasim::deltasim benchmark::benchmark fmt::fmt ZLIB::ZLIB deltasim_warnings)
target_compile_definitions(deltasim_bench PRIVATE DELTASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
