# A downstream project that embeds deltasim through its installed CMake package.
cmake_minimum_required(VERSION 3.25)
project(deltasim_consumer LANGUAGES CXX)
find_package(deltasim REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE deltasim::deltasim)
