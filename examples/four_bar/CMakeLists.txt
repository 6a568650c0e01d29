# Your own mechanism on deltasim's core, as a downstream project of the installed package:
#   cmake -S examples/four_bar -B build-four-bar -DCMAKE_PREFIX_PATH=/where/deltasim/is/installed
#   cmake --build build-four-bar && build-four-bar/four_bar four_bar.h5
cmake_minimum_required(VERSION 3.25)
project(four_bar LANGUAGES CXX)
find_package(deltasim REQUIRED)
add_executable(four_bar four_bar.cpp)
target_compile_features(four_bar PRIVATE cxx_std_20)
target_link_libraries(four_bar PRIVATE deltasim::deltasim)
