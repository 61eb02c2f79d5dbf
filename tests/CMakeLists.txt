include(Catch)

function(umbra_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} Catch2::Catch2)
  target_compile_definitions(${name} PRIVATE
    UMBRA_DATA_DIR="${UMBRA_DATA_DIR}" UMBRA_BINARY_DIR="${CMAKE_BINARY_DIR}")
  catch_discover_tests(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
endfunction()

add_library(umbra_test_main STATIC test_main.cpp)
target_link_libraries(umbra_test_main PUBLIC Catch2::Catch2)

umbra_test(test_camera SOURCES camera/test_camera.cpp DEPS umbra_camera umbra_test_main)
