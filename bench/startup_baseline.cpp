// The floor for `deltasim --version` (scripts/bench-startup, docs/bench/startup.md): the same
// line from a program that does nothing else, linked with the very shared libraries deltasim
// loads, in its order (bench/CMakeLists.txt). What deltasim takes beyond this is its own.
#include <cstdio>

#include "deltasim/version.hpp"

int main() { std::printf("deltasim %s\n", deltasim::kVersion); }
