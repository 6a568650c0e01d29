# The Python module (pybind11 from Debian's python3-pybind11), built when pybind11 and the
# interpreter's headers are found: build/python/deltasim is an importable package
# (PYTHONPATH=build/python /usr/bin/python3 -c 'import deltasim'); `cmake --install` puts it in
# the interpreter's site-packages under the prefix.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's interpreter: h5py, numpy and pybind11 are its
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "deltasim: Python module not built (needs python3-dev and python3-pybind11)")
  set(DELTASIM_PYTHON_BUILT OFF PARENT_SCOPE)
  return()
endif()
message(STATUS "deltasim: Python module for ${Python_EXECUTABLE} (${Python_VERSION})")
set(DELTASIM_PYTHON_BUILT ON PARENT_SCOPE)
set(DELTASIM_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)

# Debian's static HDF5 is not position-independent: the module takes the shared library.
find_library(DELTASIM_HDF5_SHARED NAMES hdf5_serial hdf5 HINTS ${HDF5_C_LIBRARY_DIRS}
             PATH_SUFFIXES hdf5/serial NO_CACHE REQUIRED)

set(package_dir ${PROJECT_BINARY_DIR}/python/deltasim)
pybind11_add_module(deltasim_python MODULE NO_EXTRAS module.cpp)  # no LTO: a quicker link
set_target_properties(deltasim_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(deltasim_python PRIVATE deltasim_objects ${DELTASIM_HDF5_SHARED} deltasim_warnings)
# The pure-Python part beside the module, so that build/python is the package's root; copied
# again whenever it changes (a POST_BUILD step ran only when the module was relinked).
# py.typed: the package's annotations are for type checkers too (PEP 561).
add_custom_command(OUTPUT ${package_dir}/__init__.py ${package_dir}/py.typed
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/deltasim/__init__.py ${package_dir}/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/deltasim/py.typed ${package_dir}/py.typed
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/deltasim/__init__.py ${CMAKE_CURRENT_SOURCE_DIR}/deltasim/py.typed)
add_custom_target(deltasim_python_package ALL DEPENDS ${package_dir}/__init__.py ${package_dir}/py.typed)
add_dependencies(deltasim_python_package deltasim_python)  # the module's directory first

set(DELTASIM_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the deltasim package, relative to the prefix")
install(TARGETS deltasim_python LIBRARY DESTINATION ${DELTASIM_PYTHON_INSTALL_DIR}/deltasim)
install(FILES deltasim/__init__.py deltasim/py.typed ${package_dir}/_version.py DESTINATION ${DELTASIM_PYTHON_INSTALL_DIR}/deltasim)
