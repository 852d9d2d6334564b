# Unit and reference tests: GoogleTest, tests/unit/*.cpp.
find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)  # odeint (header-only): the independent integrator, tests only
find_package(PNG REQUIRED)  # libpng (Debian libpng-dev): decodes figures and browser screenshots in the plot tests
include(GoogleTest)
# X3P tests (tests/x3p_support.hpp): libzip builds archives, pugixml reads a written main.xml, and nettle
# computes MD5 independently of the library's libmd.
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
# The openGPS sample files (README there), read by the interop tests when present: never copied here.
if(EXISTS "${PROJECT_SOURCE_DIR}/../shared/data/x3p")
  set(x3p_default "${PROJECT_SOURCE_DIR}/../shared/data/x3p")
elseif(EXISTS "/work/shared/data/x3p")
  set(x3p_default "/work/shared/data/x3p")
else()
  set(x3p_default "${PROJECT_SOURCE_DIR}/../shared/data/x3p")
endif()
set(SCANBOUND_X3P_SAMPLES "${x3p_default}" CACHE PATH "Folder of the openGPS X3P sample files (interop tests skip without it)")

# Two executables, each registered per test case (ctest runs every case in its own process):
# scanbound_library_tests from tests/unit/test_*.cpp, scanbound_cli_tests from tests/unit/cli_*.cpp.
# Fewer executables link faster than one per file; both share one precompiled header of the heavy
# third-party headers (GoogleTest, nlohmann-json, fmt, Eigen, Boost.Odeint), which is most of each
# file's compile time (docs/develop.md, "Build setup").
# With SCANBOUND_SANITIZED_TWIN the test files are compiled once (an object library per group) and
# linked twice: against the product and against the sanitized twin (scanbound_library_tests_san,
# scanbound_cli_tests_san; tests prefixed "San.", label san). The test code itself is not
# instrumented; the library and the program it runs are. tests/variant.cpp, compiled into each
# executable, tells the tests which program they run (support.hpp scanbound_test_cli) and whether it
# is sanitized.
file(GLOB SCANBOUND_LIBRARY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
file(GLOB SCANBOUND_CLI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/cli_*.cpp)
if(NOT SCANBOUND_BUILD_EXAMPLES)
  list(REMOVE_ITEM SCANBOUND_LIBRARY_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_examples.cpp)
endif()
set(SCANBOUND_TEST_PCH_HEADERS
  <gtest/gtest.h> <nlohmann/json.hpp> <fmt/format.h> <Eigen/Core> <Eigen/Dense> <boost/numeric/odeint.hpp>
  <algorithm> <array> <chrono> <cmath> <complex> <cstdio> <cstdlib> <filesystem> <fstream> <functional>
  <limits> <map> <numbers> <random> <regex> <set> <sstream> <string> <vector>)
set(SCANBOUND_TEST_THIRD_PARTY fmt::fmt nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main Eigen3::Eigen
    Boost::headers PNG::PNG PkgConfig::LIBZIP PkgConfig::PUGIXML PkgConfig::NETTLE)
set(variants "")
if(TARGET scanbound_cli_san)
  set(variants _san)
endif()
foreach(group library cli)
  set(objects scanbound_${group}_test_objects)
  if(group STREQUAL "library")
    add_library(${objects} OBJECT ${SCANBOUND_LIBRARY_TEST_SOURCES})
  else()
    add_library(${objects} OBJECT ${SCANBOUND_CLI_TEST_SOURCES})
  endif()
  # Compiled against the library's headers only: which library is linked is the executable's choice.
  target_include_directories(${objects} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             $<TARGET_PROPERTY:scanbound_core,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(${objects} PRIVATE ${SCANBOUND_TEST_THIRD_PARTY})
  # No absolute path in the test files' compile lines: the source and sample folders are defined in
  # variant.cpp alone (read through support.hpp), so that ccache serves the test files and their
  # precompiled header to a clone at another path (its base_dir rewrites paths of the command line,
  # not inside a -D value).
  target_compile_definitions(${objects} PRIVATE SCANBOUND_CLI=scanbound_test_cli)
  if(SCANBOUND_PCH)
    if(group STREQUAL "library")
      target_precompile_headers(${objects} PRIVATE ${SCANBOUND_TEST_PCH_HEADERS})
    else()
      target_precompile_headers(${objects} REUSE_FROM scanbound_library_test_objects)
    endif()
  endif()
  foreach(sfx "" ${variants})
    set(name scanbound_${group}_tests${sfx})
    add_executable(${name} variant.cpp)
    target_link_libraries(${name} PRIVATE ${objects} scanbound_plot${sfx} scanbound_json${sfx} ${SCANBOUND_TEST_THIRD_PARTY})
    if(TARGET scanbound_cli${sfx})
      set(cli "$<TARGET_FILE:scanbound_cli${sfx}>")
    else()
      set(cli "")
    endif()
    target_compile_definitions(${name} PRIVATE SCANBOUND_VARIANT_CLI="${cli}"
      SCANBOUND_VARIANT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SCANBOUND_VARIANT_X3P_SAMPLES="${SCANBOUND_X3P_SAMPLES}")
    if(sfx STREQUAL "_san")
      target_compile_definitions(${name} PRIVATE SCANBOUND_VARIANT_SANITIZED=1)
      gtest_discover_tests(${name} TEST_PREFIX San. DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600 LABELS san)
    else()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endforeach()
endforeach()
if(SCANBOUND_BUILD_EXAMPLES)
  set_source_files_properties(unit/test_examples.cpp PROPERTIES COMPILE_DEFINITIONS
    "EXAMPLE_01=\"$<TARGET_FILE:example_01_simulate>\";EXAMPLE_02=\"$<TARGET_FILE:example_02_plan>\";EXAMPLE_03=\"$<TARGET_FILE:example_03_identify>\";EXAMPLE_04=\"$<TARGET_FILE:example_04_spectrum>\"")
  add_dependencies(scanbound_library_test_objects example_01_simulate example_02_plan example_03_identify example_04_spectrum)
endif()

# CLI tests are GoogleTest cases too (tests/unit/cli_*.cpp): they run the built program through
# tests/support.hpp's run_cli and match its output, exit code and files.

# The library as a user's project takes it (tests/consumer): installed + find_package, and
# add_subdirectory. Run once, against the product: they build a consumer of their own.
add_test(NAME Consumer.FindPackageAfterInstall
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh install ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME Consumer.AddSubdirectory
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh subdir ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# COST: started first, so that the other cases fill the second core while they build.
set_tests_properties(Consumer.FindPackageAfterInstall Consumer.AddSubdirectory PROPERTIES
                     LABELS consumer TIMEOUT 900 COST 1000)

# The layering and the vocabulary (scripts/check_layering.py): no module includes a higher layer, src/detail
# defines no public API, no library string names a command-line flag.
add_test(NAME Layering.NoBackEdgesAndNoFlagsInTheLibrary
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layering.py ${PROJECT_SOURCE_DIR})

# The Python module (tests/python, pytest from Debian's python3-pytest), one ctest entry per file, run on
# the build tree's package (BUILD/python). Run against the product only: a sanitized module would need the
# ASan runtime preloaded into python3. Each file has its own --basetemp: pytest processes running side by
# side (ctest -j) otherwise share /tmp/pytest-of-USER, whose rotation can remove another run's tmp_path.
if(TARGET scanbound_python)
  file(GLOB SCANBOUND_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  set(cli_env)
  if(TARGET scanbound_cli)
    set(cli_env "SCANBOUND_CLI=$<TARGET_FILE:scanbound_cli>")
  endif()
  foreach(test_file ${SCANBOUND_PYTHON_TESTS})
    get_filename_component(name ${test_file} NAME_WE)
    add_test(NAME Python.${name}
             COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
                     SCANBOUND_SOURCE_DIR=${PROJECT_SOURCE_DIR} ${cli_env}
                     ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     --basetemp=${PROJECT_BINARY_DIR}/pytest-tmp-${name} ${test_file})
    set_tests_properties(Python.${name} PROPERTIES LABELS python TIMEOUT 600)
  endforeach()
  set_tests_properties(Python.test_pip_scratch PROPERTIES LABELS "python;pip;slow" TIMEOUT 3600)
endif()
if(TARGET scanbound_python AND SCANBOUND_INSTALL)
  add_test(NAME Python.InstallAndImport
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/check_install.sh ${PROJECT_BINARY_DIR}
                   ${SCANBOUND_PYTHON_INSTALL_DIR} ${Python3_EXECUTABLE})
  set_tests_properties(Python.InstallAndImport PROPERTIES LABELS python TIMEOUT 300)
endif()
