# The Python module scanbound (docs/python.md): python/src/*.cpp -> the extension scanbound._scanbound,
# python/scanbound/*.py -> the package around it. Both land in BUILD/python/scanbound, so that
#   PYTHONPATH=BUILD/python /usr/bin/python3 -c 'import scanbound'
# imports from the build tree. The top-level CMakeLists.txt found Python3 (pinned to /usr/bin/python3)
# and pybind11 before adding this directory.
file(GLOB SCANBOUND_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB SCANBOUND_PYTHON_PACKAGE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scanbound/*.py)
set(SCANBOUND_PYTHON_TREE ${CMAKE_CURRENT_BINARY_DIR})

# NO_EXTRAS: no link-time optimisation (a serial LTO link of the module took longer than compiling it);
# hidden visibility as pybind11 recommends.
pybind11_add_module(scanbound_python MODULE NO_EXTRAS ${SCANBOUND_PYTHON_SOURCES})
set_target_properties(scanbound_python PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
set_target_properties(scanbound_python PROPERTIES
  OUTPUT_NAME _scanbound
  LIBRARY_OUTPUT_DIRECTORY ${SCANBOUND_PYTHON_TREE}/scanbound)
target_link_libraries(scanbound_python PRIVATE scanbound::core scanbound::json)
target_include_directories(scanbound_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# NumPy's headers are not needed (pybind11/numpy.h talks to NumPy through its C API at run time); NumPy
# is found to make sure the interpreter that runs the tests has it.
if(SCANBOUND_PCH)
  target_precompile_headers(scanbound_python PRIVATE <pybind11/pybind11.h> <pybind11/numpy.h> <pybind11/stl.h>
                            <Eigen/Core> <string> <vector>)
endif()

# The pure-Python part, copied next to the extension at build time (edits are picked up by the next build).
set(copied)
foreach(f ${SCANBOUND_PYTHON_PACKAGE})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${SCANBOUND_PYTHON_TREE}/scanbound/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${SCANBOUND_PYTHON_TREE}/scanbound/${name}
                     DEPENDS ${f} VERBATIM)
  list(APPEND copied ${SCANBOUND_PYTHON_TREE}/scanbound/${name})
endforeach()
add_custom_target(scanbound_python_package ALL DEPENDS ${copied})
add_dependencies(scanbound_python scanbound_python_package)

if(SCANBOUND_INSTALL)
  install(TARGETS scanbound_python LIBRARY DESTINATION ${SCANBOUND_PYTHON_INSTALL_DIR}/scanbound COMPONENT python)
  install(FILES ${SCANBOUND_PYTHON_PACKAGE} DESTINATION ${SCANBOUND_PYTHON_INSTALL_DIR}/scanbound COMPONENT python)
endif()
