cmake_minimum_required(VERSION 3.25)
project(scanbound VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SCANBOUND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SCANBOUND_TESTS "Build the tests" ON)
option(SCANBOUND_BENCH "Build the benchmarks" ON)
if(SCANBOUND_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # ASan's instrumentation makes g++ 12 report libstdc++'s own std::regex/std::function internals as
  # "may be used uninitialized" (false positives, known with -fsanitize); the Release build keeps the warning.
  add_compile_options(-Wno-maybe-uninitialized)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

# Dependencies: all from Debian (scripts/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

# Library: every src/*.cpp and src/detail/*.cpp (new files are picked up on the next configure).
file(GLOB SCANBOUND_SOURCES CONFIGURE_DEPENDS src/*.cpp src/detail/*.cpp)
add_library(scanbound STATIC ${SCANBOUND_SOURCES})
target_include_directories(scanbound PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(scanbound PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
                                PRIVATE PkgConfig::TOMLPP PkgConfig::FFTW3)
# glibc's vector math library (libmvec, part of libc6-dev) for the simulation's block sine
# (src/detail/vec_math.cpp); without it that file falls back to std::sin.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  find_library(SCANBOUND_LIBMVEC mvec)
  if(SCANBOUND_LIBMVEC)
    set_source_files_properties(src/detail/vec_math.cpp PROPERTIES COMPILE_DEFINITIONS SCANBOUND_LIBMVEC=1)
    target_link_libraries(scanbound PRIVATE ${SCANBOUND_LIBMVEC})
  endif()
endif()

# Command-line program: cli/*.cpp, each subcommand registers itself (cli/command.hpp).
file(GLOB SCANBOUND_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(scanbound_cli ${SCANBOUND_CLI_SOURCES})
set_target_properties(scanbound_cli PROPERTIES OUTPUT_NAME scanbound)
target_link_libraries(scanbound_cli PRIVATE scanbound CLI11::CLI11)

if(SCANBOUND_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCANBOUND_BENCH AND NOT SCANBOUND_SANITIZE)
  add_subdirectory(bench)
endif()
