# With DELTASIM_STATIC_DEPS, an executable whose property DELTASIM_STATIC_LINK is ON (deltasim)
# also takes KLU with the SuiteSparse parts under it, zlib and szip from their static archives:
# eight shared libraries fewer to map and relocate at every start (docs/bench/startup.md). Per
# target, because Debian's archives are not position-independent: the Python module, a shared
# object, keeps the shared libraries. Included before find_package(SUNDIALS), whose config makes
# SUNDIALS::KLU only when it does not exist yet.
set(DELTASIM_STATIC_LINK "$<BOOL:$<TARGET_PROPERTY:DELTASIM_STATIC_LINK>>")
find_path(DELTASIM_KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
add_library(SUNDIALS::KLU INTERFACE IMPORTED)
target_include_directories(SUNDIALS::KLU INTERFACE ${DELTASIM_KLU_INCLUDE_DIR})
foreach(lib klu amd colamd btf suitesparseconfig)  # each before what it needs
  find_library(DELTASIM_${lib}_STATIC NAMES lib${lib}.a REQUIRED)
  find_library(DELTASIM_${lib}_SHARED NAMES ${lib} REQUIRED)
  target_link_libraries(SUNDIALS::KLU INTERFACE
    "$<IF:${DELTASIM_STATIC_LINK},${DELTASIM_${lib}_STATIC},${DELTASIM_${lib}_SHARED}>")
endforeach()
# SuiteSparse 7 (Debian 13) times itself with OpenMP's clock: its static config library needs libgomp.
file(STRINGS ${DELTASIM_KLU_INCLUDE_DIR}/SuiteSparse_config.h _ss_main REGEX "^#define SUITESPARSE_MAIN_VERSION")
string(REGEX MATCH "[0-9]+" DELTASIM_SUITESPARSE_MAJOR "${_ss_main}")
if(DELTASIM_SUITESPARSE_MAJOR GREATER_EQUAL 7)
  target_link_libraries(SUNDIALS::KLU INTERFACE "$<${DELTASIM_STATIC_LINK}:-lgomp>")
endif()
# HDF5's filters (see libhdf5.settings), by name, not path: the exported package must not carry
# this machine's paths. szip is libaec's. (HDF5 1.14's curl and crypto: CMakeLists.txt.)
find_library(DELTASIM_SZIP_LIBRARY NAMES sz REQUIRED)
set(DELTASIM_HDF5_FILTER_LIBRARIES "$<IF:${DELTASIM_STATIC_LINK},-l:libz.a,ZLIB::ZLIB>"
    "$<IF:${DELTASIM_STATIC_LINK},-l:libsz.a;-l:libaec.a,sz>")
