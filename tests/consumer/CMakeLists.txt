# A program of a user's own that takes scanbound as a package (find_package, after cmake --install)
# or as a subdirectory (-DSCANBOUND_SOURCE=path): tests/consumer/run.sh builds it both ways. It sets
# no C++ standard of its own: scanbound's targets must bring C++20.
cmake_minimum_required(VERSION 3.25)
project(scanbound_consumer LANGUAGES CXX)
set(SCANBOUND_SOURCE "" CACHE PATH "scanbound's source tree: add_subdirectory instead of find_package")
if(SCANBOUND_SOURCE)
  add_subdirectory(${SCANBOUND_SOURCE} scanbound)
else()
  find_package(scanbound 0.1 REQUIRED)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE scanbound::core)
