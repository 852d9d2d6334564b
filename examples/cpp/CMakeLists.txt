# Numbered example programs (docs/library.md); tests/unit/test_examples.cpp runs each and checks its
# output against independent values.
file(GLOB SCANBOUND_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9]_*.cpp)
foreach(src ${SCANBOUND_EXAMPLES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  target_link_libraries(example_${name} PRIVATE scanbound::core)
endforeach()
