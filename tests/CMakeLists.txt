# Unit and reference tests: one GoogleTest executable per tests/unit/*.cpp (registered per test case).
find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)  # odeint (header-only): the independent integrator, tests only
find_package(PNG REQUIRED)  # libpng (Debian libpng-dev): decodes figures and browser screenshots in the plot tests
include(GoogleTest)

file(GLOB SCANBOUND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
foreach(src ${SCANBOUND_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "test_examples" AND NOT SCANBOUND_BUILD_EXAMPLES)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE scanbound::plot scanbound::json fmt::fmt nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main Boost::headers)
  if(name MATCHES "plot|paper")
    target_link_libraries(${name} PRIVATE PNG::PNG)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SCANBOUND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCANBOUND_CLI="$<TARGET_FILE:scanbound_cli>")
  if(name STREQUAL "test_examples")
    target_compile_definitions(${name} PRIVATE
      EXAMPLE_01="$<TARGET_FILE:example_01_simulate>" EXAMPLE_02="$<TARGET_FILE:example_02_plan>"
      EXAMPLE_03="$<TARGET_FILE:example_03_identify>" EXAMPLE_04="$<TARGET_FILE:example_04_spectrum>")
    add_dependencies(${name} example_01_simulate example_02_plan example_03_identify example_04_spectrum)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# CLI tests are GoogleTest cases too (tests/unit/cli_*.cpp): they run the built program through
# tests/support.hpp's run_cli and match its output, exit code and files.

# The library as a user's project takes it (tests/consumer): installed + find_package, and
# add_subdirectory. Not in the sanitizer run (they build their own copy; label nosan).
add_test(NAME Consumer.FindPackageAfterInstall
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh install ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME Consumer.AddSubdirectory
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh subdir ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Consumer.FindPackageAfterInstall Consumer.AddSubdirectory PROPERTIES
                     LABELS nosan TIMEOUT 900)

# The layering and the vocabulary (scripts/check_layering.py): no module includes a higher layer, src/detail
# defines no public API, no library string names a command-line flag.
add_test(NAME Layering.NoBackEdgesAndNoFlagsInTheLibrary
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layering.py ${PROJECT_SOURCE_DIR})
