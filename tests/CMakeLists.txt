# Unit and reference tests: one GoogleTest executable per tests/unit/*.cpp (registered per test case).
find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)  # odeint (header-only): the independent integrator, tests only
find_package(PNG REQUIRED)  # libpng (Debian libpng-dev): decodes figures and browser screenshots in the plot tests
include(GoogleTest)

file(GLOB SCANBOUND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
foreach(src ${SCANBOUND_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE scanbound GTest::gtest GTest::gtest_main Boost::headers)
  if(name MATCHES "plot|paper")
    target_link_libraries(${name} PRIVATE PNG::PNG)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SCANBOUND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCANBOUND_CLI="$<TARGET_FILE:scanbound_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# CLI tests are GoogleTest cases too (tests/unit/cli_*.cpp): they run the built program through
# tests/support.hpp's run_cli and match its output, exit code and files.
