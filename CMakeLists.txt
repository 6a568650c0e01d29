cmake_minimum_required(VERSION 3.25)
project(deltasim VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Variable-step DAE simulator for 3-DOF Delta parallel robots")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings are errors in CI (CI=true in the environment) and opt-in elsewhere.
if(DEFINED ENV{CI})
  set(_werror_default ON)
else()
  set(_werror_default OFF)
endif()
option(DELTASIM_WERROR "Treat compiler warnings as errors" ${_werror_default})
option(DELTASIM_BUILD_TESTS "Build the test suite" ON)
option(DELTASIM_BUILD_BENCH "Build the benchmarks" ON)
option(DELTASIM_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DELTASIM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(DELTASIM_SANITIZE OR DELTASIM_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DELTASIM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage feedback from the library too
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Linking HDF5 and SUNDIALS statically takes ~30 shared libraries (HDF5's curl, TLS and Kerberos
# chain) out of process start-up, which dominated the run time of short cases (docs/solver.md).
option(DELTASIM_STATIC_DEPS "Link HDF5 and SUNDIALS statically into deltasim" ON)
if(DELTASIM_STATIC_DEPS)
  set(HDF5_USE_STATIC_LIBRARIES ON)
  set(DELTASIM_SUNDIALS_LINK static)
  include(cmake/static_deps.cmake)
else()
  set(DELTASIM_SUNDIALS_LINK shared)
endif()
find_package(SUNDIALS 6 REQUIRED CONFIG)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
set(DELTASIM_HDF5_LIBRARIES hdf5::hdf5)
if(DELTASIM_STATIC_DEPS)
  # The static archive needs its filters' libraries.
  list(APPEND DELTASIM_HDF5_LIBRARIES ${DELTASIM_HDF5_FILTER_LIBRARIES} ${CMAKE_DL_LIBS} m)
  # HDF5 1.14 (Debian 13) registers its S3 driver at start, so its archive needs curl and OpenSSL's
  # crypto (shared libraries; 1.10 on Debian 12 never pulls that driver in).
  if(HDF5_VERSION VERSION_GREATER_EQUAL 1.12)
    list(APPEND DELTASIM_HDF5_LIBRARIES curl crypto)
  endif()
endif()
# The SUNDIALS parts deltasim uses (tests of internals include their headers too: Debian 13's
# SUNDIALS is built with MPI, and its headers need MPI's).
set(DELTASIM_SUNDIALS_TARGETS)
foreach(part idas arkode nvecserial sunmatrixsparse sunmatrixdense sunlinsolklu sunlinsoldense)
  list(APPEND DELTASIM_SUNDIALS_TARGETS SUNDIALS::${part}_${DELTASIM_SUNDIALS_LINK})
endforeach()
find_package(tomlplusplus 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 2 REQUIRED)

# Warnings for the project's own targets only.
add_library(deltasim_warnings INTERFACE)
target_compile_options(deltasim_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Wimplicit-fallthrough
  $<$<BOOL:${DELTASIM_WERROR}>:-Werror>)

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/deltasim/version.hpp @ONLY)
# The bundled catalogues (cases/catalogs/) compiled in: `deltasim size` needs no data files.
set(DELTASIM_CATALOG_FILES cases/catalogs/servo-motors.toml cases/catalogs/planetary-gearboxes.toml)
file(READ cases/catalogs/servo-motors.toml DELTASIM_MOTOR_CATALOG)
file(READ cases/catalogs/planetary-gearboxes.toml DELTASIM_GEARBOX_CATALOG)
if(DELTASIM_MOTOR_CATALOG MATCHES "\\)deltasim_catalog" OR DELTASIM_GEARBOX_CATALOG MATCHES "\\)deltasim_catalog")
  message(FATAL_ERROR "a bundled catalogue holds the raw string's delimiter")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DELTASIM_CATALOG_FILES})
configure_file(cmake/bundled_catalogs.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/bundled_catalogs.cpp @ONLY)
# The Python package's version, also for its copy without the compiled module (the plot scripts').
configure_file(cmake/version.py.in ${CMAKE_CURRENT_BINARY_DIR}/python/deltasim/_version.py @ONLY)

add_subdirectory(src)
option(DELTASIM_PYTHON "Build the Python module when pybind11 and the Python headers are found" ON)
set(DELTASIM_PYTHON_BUILT OFF)
if(DELTASIM_PYTHON AND NOT DELTASIM_SANITIZE AND NOT DELTASIM_FUZZ)
  add_subdirectory(python)
endif()
if(DELTASIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DELTASIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DELTASIM_FUZZ)
  add_subdirectory(fuzz)
endif()

# Exported CMake package: find_package(deltasim) gives deltasim::deltasim.
install(DIRECTORY include/deltasim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/deltasim/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/deltasim)
install(EXPORT deltasimTargets NAMESPACE deltasim::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/deltasim)
configure_package_config_file(cmake/deltasimConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/deltasimConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/deltasim)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/deltasimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
# The bundled cases and the plotting scripts (with the pure-Python reader they import).
install(DIRECTORY cases/ DESTINATION ${CMAKE_INSTALL_DATADIR}/deltasim/cases)
install(PROGRAMS postprocess/plot_run.py postprocess/plot_compare.py postprocess/plot_drift.py postprocess/plot_sweep.py
                 postprocess/plot_torque_speed.py postprocess/plot_size.py
                 postprocess/animate.py postprocess/plot_workspace.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/deltasim/postprocess)
install(FILES python/deltasim/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/python/deltasim/_version.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/deltasim/python/deltasim)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/deltasimConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/deltasimConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/deltasim)
