cmake_minimum_required(VERSION 3.25)
project(scanbound VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Dynamic deviation of contact scanning probes and the fastest scan within a tolerance")

# Targets (docs/library.md):
#   scanbound::core  the numerical library: units, io, probe, surface, motion, simulate, deviation,
#                    filter, spectrum, identify, plan. Spawns no process, writes no HTML.
#   scanbound::plot  figures (gnuplot), the HTML report and the paper check, on top of core.
#   scanbound        the command-line program (target scanbound_cli).
# A project that takes scanbound by add_subdirectory or find_package(scanbound) gets C++20 through
# the targets' compile features; tests, CLI and examples are built only when scanbound is the
# top-level project, benchmarks only when asked (make bench).
option(SCANBOUND_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(SCANBOUND_BUILD_CLI "Build the scanbound command-line program" ${PROJECT_IS_TOP_LEVEL})
option(SCANBOUND_BUILD_EXAMPLES "Build the example programs (examples/cpp)" ${PROJECT_IS_TOP_LEVEL})
option(SCANBOUND_BUILD_BENCH "Build the benchmarks (make bench)" OFF)
option(SCANBOUND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SCANBOUND_INSTALL "Generate the install rules" ${PROJECT_IS_TOP_LEVEL})
option(SCANBOUND_BUILD_FUZZ "Build the parsers' fuzz targets with libFuzzer (clang; make fuzz)" OFF)
# make test: beside the product, a sanitized twin of the library and the CLI (ASan + UBSan, -O1 -g1,
# suffix _san), and the whole suite runs against both: the test files are compiled once and linked
# twice (docs/develop.md, "Build setup"). SCANBOUND_SANITIZE instead instruments every target.
option(SCANBOUND_SANITIZED_TWIN "Also build the library and CLI sanitized and run every test against them too" OFF)
# Build speed (docs/develop.md, "Build setup"): precompiled headers for the library, the CLI and the
# tests, and the CLI's files compiled in two unity batches. Neither changes what is built, only how fast.
option(SCANBOUND_PCH "Precompiled headers (third-party and standard headers) for scanbound's targets" ON)
option(SCANBOUND_UNITY_CLI "Compile cli/*.cpp as a unity build (two batches)" ${PROJECT_IS_TOP_LEVEL})

if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
endif()
if(SCANBOUND_BUILD_FUZZ)
  # Coverage instrumentation for libFuzzer in every target, with ASan + UBSan (fuzz/README.md).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# Warnings for scanbound's own targets (directory scope: a parent project's flags are untouched).
add_compile_options(-Wall -Wextra -Wpedantic)

# Dependencies: all from Debian (scripts/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
# X3P files (src/x3p.cpp): the zip container, main.xml, and the MD5 checksums.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(PUGIXML REQUIRED IMPORTED_TARGET pugixml)
pkg_check_modules(LIBMD REQUIRED IMPORTED_TARGET libmd)

include(GNUInstallDirs)

# include/scanbound/version.hpp is generated from project(VERSION) into the build tree.
configure_file(include/scanbound/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/scanbound/version.hpp @ONLY)

# The figure layer: every other src/*.cpp and src/<module>/*.cpp (detail/, plan/, identify/) is core (new files are picked up on the
# next configure).
set(SCANBOUND_PLOT_SOURCES src/plot.cpp src/plot_figures.cpp src/report.cpp src/paper.cpp)
file(GLOB SCANBOUND_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp src/*/*.cpp)
set(SCANBOUND_JSON_SOURCES src/json.cpp)
foreach(f ${SCANBOUND_PLOT_SOURCES} ${SCANBOUND_JSON_SOURCES})
  list(REMOVE_ITEM SCANBOUND_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()

# The sanitizer flags, for SCANBOUND_SANITIZE (every target) and for the twin's targets.
set(SCANBOUND_SANITIZER_COMPILE_OPTIONS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
    # ASan's instrumentation makes g++ 12 report libstdc++'s own std::regex/std::function internals as
    # "may be used uninitialized" (false positives, known with -fsanitize); the Release build keeps the warning.
    -Wno-maybe-uninitialized)
set(SCANBOUND_SANITIZER_LINK_OPTIONS -fsanitize=address,undefined)
if(SCANBOUND_SANITIZE)
  add_compile_options(${SCANBOUND_SANITIZER_COMPILE_OPTIONS})
  add_link_options(${SCANBOUND_SANITIZER_LINK_OPTIONS})
endif()

# The three library targets and the CLI of one variant: SUFFIX "" is the product (scanbound::core,
# ::plot, ::json, the program scanbound); "_san" is the sanitized twin (scanbound_core_san, ...,
# BUILD/sanitized/scanbound), not installed. Both compile the same sources.
function(scanbound_add_targets sfx)
  set(core scanbound_core${sfx})
  set(plot scanbound_plot${sfx})
  set(json scanbound_json${sfx})
  add_library(${core} STATIC ${SCANBOUND_CORE_SOURCES})
  add_library(${plot} STATIC ${SCANBOUND_PLOT_SOURCES})
  # The results as JSON (json.hpp): optional for a consumer, since its public header is nlohmann-json's.
  add_library(${json} STATIC ${SCANBOUND_JSON_SOURCES})
  foreach(pair "${core};core" "${plot};plot" "${json};json")
    list(GET pair 0 target)
    list(GET pair 1 export_name)
    target_compile_features(${target} PUBLIC cxx_std_20)
    target_include_directories(${target}
      PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
             $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    if(sfx STREQUAL "")
      set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
      add_library(scanbound::${export_name} ALIAS ${target})
    endif()
  endforeach()
  # Eigen is in a public header (simulate.hpp: the state-space matrices); the rest is private.
  target_link_libraries(${core} PUBLIC Eigen3::Eigen
                                PRIVATE fmt::fmt nlohmann_json::nlohmann_json PkgConfig::TOMLPP PkgConfig::FFTW3
                                        PkgConfig::LIBZIP PkgConfig::PUGIXML PkgConfig::LIBMD)
  if(SCANBOUND_LIBMVEC)
    target_link_libraries(${core} PRIVATE ${SCANBOUND_LIBMVEC})
  endif()
  target_link_libraries(${plot} PUBLIC ${core} PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
  target_link_libraries(${json} PUBLIC ${core} nlohmann_json::nlohmann_json)
  # Build speed: half of a library file's compile time is parsing Eigen, fmt and the standard headers.
  if(SCANBOUND_PCH)
    target_precompile_headers(${core} PRIVATE <Eigen/Core> <fmt/format.h>
                              <algorithm> <cmath> <cstddef> <limits> <numbers> <string> <vector>)
  endif()

  # Command-line program: cli/*.cpp, each subcommand registers itself (cli/command.hpp).
  if(SCANBOUND_BUILD_CLI)
    set(cli scanbound_cli${sfx})
    add_executable(${cli} ${SCANBOUND_CLI_BUILD_SOURCES})
    set_target_properties(${cli} PROPERTIES OUTPUT_NAME scanbound)
    target_link_libraries(${cli} PRIVATE ${plot} ${json} CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
    if(SCANBOUND_PCH)
      target_precompile_headers(${cli} PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h>
                                <algorithm> <cmath> <filesystem> <functional> <iostream> <set> <string> <vector>)
    endif()
  endif()

  # The twin: ASan + UBSan at -O1 -g1 (line tables: stack traces keep file and line; a sanitized file
  # compiles in about half the CPU time of -O2 -g). A target option comes after the build type's -O3.
  if(sfx STREQUAL "_san")
    foreach(target ${core} ${plot} ${json} ${cli})
      # --param asan-globals=0: no redzones around globals. With UBSan beside it, ASan put redzones
      # around each of UBSan's ~10^5 static check descriptors and registered them all at every start:
      # a 16 MB .data (the product's: 14 kB) and a third of each sanitized process's start, and the
      # suite starts thousands. Heap, stack and use-after-free checks are unchanged; an overflow of a
      # global array is what the twin no longer sees (the library has a handful: window coefficients, a
      # PNG trailer).
      target_compile_options(${target} PRIVATE ${SCANBOUND_SANITIZER_COMPILE_OPTIONS} -O1 -g1 --param=asan-globals=0)
    endforeach()
    # -no-pie for every executable linked to the twin (the CLI, the test and fuzz-replay programs): a
    # sanitized position-independent executable spends most of its start in the dynamic loader's
    # relative relocations (ASan's metadata of every global), and the suite starts one such process
    # per test and per CLI call: `sanitized/scanbound --version` took 350 ms against 32 ms for the
    # product (perf: 21 % _dl_relocate_object, 21 % page faults of the relocated pages).
    target_link_options(${core} INTERFACE ${SCANBOUND_SANITIZER_LINK_OPTIONS} -no-pie)
    if(SCANBOUND_BUILD_CLI)
      set_target_properties(${cli} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/sanitized)
    endif()
  endif()
endfunction()

# glibc's vector math library (libmvec, part of libc6-dev) for the simulation's block sine
# (src/detail/vec_math.cpp); without it that file falls back to std::sin.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  find_library(SCANBOUND_LIBMVEC mvec)
  if(SCANBOUND_LIBMVEC)
    set_source_files_properties(src/detail/vec_math.cpp PROPERTIES COMPILE_DEFINITIONS SCANBOUND_LIBMVEC=1)
  endif()
endif()
if(SCANBOUND_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  file(GLOB SCANBOUND_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
  # Every cli/*.cpp parses CLI11, nlohmann-json and fmt and generates code for the same header-only
  # CLI11 functions and JSON instantiations; two unity batches (one per core) do that twice instead of
  # once per file, and the precompiled header takes the parsing out of each batch. The batches are
  # written here, not by CMake's UNITY_BUILD: CMake's include each file by its absolute path, so a
  # clone at another path missed ccache every time; these include it relative to the batch file.
  set(SCANBOUND_CLI_BUILD_SOURCES ${SCANBOUND_CLI_SOURCES})
  if(SCANBOUND_UNITY_CLI)
    list(LENGTH SCANBOUND_CLI_SOURCES n)
    math(EXPR half "(${n} + 1) / 2")
    set(unity_dir ${CMAKE_CURRENT_BINARY_DIR}/cli_unity)
    set(SCANBOUND_CLI_BUILD_SOURCES "")
    foreach(batch 0 1)
      set(content "// Generated by CMakeLists.txt (SCANBOUND_UNITY_CLI): one translation unit of cli/*.cpp.\n")
      foreach(i RANGE ${n})
        math(EXPR b "${i} / ${half}")
        if(i LESS n AND b EQUAL batch)
          list(GET SCANBOUND_CLI_SOURCES ${i} src)
          file(RELATIVE_PATH rel ${unity_dir} ${src})
          string(APPEND content "#include \"${rel}\"\n")
        endif()
      endforeach()
      file(CONFIGURE OUTPUT ${unity_dir}/batch_${batch}.cpp CONTENT "${content}" @ONLY)
      list(APPEND SCANBOUND_CLI_BUILD_SOURCES ${unity_dir}/batch_${batch}.cpp)
    endforeach()
  endif()
endif()
scanbound_add_targets("")
if(SCANBOUND_SANITIZED_TWIN)
  if(SCANBOUND_SANITIZE OR SCANBOUND_BUILD_FUZZ)
    message(FATAL_ERROR "SCANBOUND_SANITIZED_TWIN is for a plain build: SCANBOUND_SANITIZE and SCANBOUND_BUILD_FUZZ instrument every target already")
  endif()
  scanbound_add_targets(_san)
endif()

if(SCANBOUND_INSTALL)
  include(CMakePackageConfigHelpers)
  set(SCANBOUND_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/scanbound)
  install(TARGETS scanbound_core scanbound_plot scanbound_json EXPORT scanboundTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY include/scanbound DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/scanbound/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scanbound)
  if(SCANBOUND_BUILD_CLI)
    install(TARGETS scanbound_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
  install(EXPORT scanboundTargets NAMESPACE scanbound:: DESTINATION ${SCANBOUND_CMAKE_DIR})
  configure_package_config_file(cmake/scanboundConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/scanboundConfig.cmake
                                INSTALL_DESTINATION ${SCANBOUND_CMAKE_DIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/scanboundConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/scanboundConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/scanboundConfigVersion.cmake
          DESTINATION ${SCANBOUND_CMAKE_DIR})
  install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/scanbound)
endif()

# The Python module (python/, docs/python.md): on by default when scanbound is the top-level project and
# pybind11 (Debian pybind11-dev) and /usr/bin/python3 with NumPy are found. Off by default in the
# sanitizer and fuzz builds: an ASan-instrumented module needs the ASan runtime preloaded into python3.
set(SCANBOUND_PYTHON_DEFAULT OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT SCANBOUND_SANITIZE AND NOT SCANBOUND_BUILD_FUZZ
   AND (NOT DEFINED SCANBOUND_BUILD_PYTHON OR SCANBOUND_BUILD_PYTHON))
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for (Debian's)")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
  if(Python3_FOUND AND Python3_NumPy_FOUND)
    find_package(pybind11 CONFIG QUIET)
    if(pybind11_FOUND)
      set(SCANBOUND_PYTHON_DEFAULT ON)
    endif()
  endif()
endif()
option(SCANBOUND_BUILD_PYTHON "Build the Python module scanbound (pybind11; python/)" ${SCANBOUND_PYTHON_DEFAULT})
if(SCANBOUND_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    find_package(Python3 COMPONENTS Interpreter Development.Module NumPy REQUIRED)
    find_package(pybind11 CONFIG REQUIRED)
  endif()
  # Relative to the install prefix: Debian's python3 finds PREFIX/lib/python3.X/dist-packages for the
  # default prefix /usr/local (site.getsitepackages()).
  set(SCANBOUND_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
      CACHE STRING "Where cmake --install puts the Python package scanbound (relative to the prefix, or absolute)")
  add_subdirectory(python)
endif()

if(SCANBOUND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCANBOUND_BUILD_TESTS OR SCANBOUND_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(SCANBOUND_BUILD_EXAMPLES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/cpp/CMakeLists.txt)
  add_subdirectory(examples/cpp)
endif()
if(SCANBOUND_BUILD_BENCH AND NOT SCANBOUND_SANITIZE)
  add_subdirectory(bench)
endif()
