cmake_minimum_required(VERSION 3.20)
project(umbra VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# The fuzz build (make fuzz): clang with libFuzzer's coverage, AddressSanitizer and UBSan in every library, so
# that the harnesses in tests/fuzz see the parsers' branches and any memory error ends the run.
option(UMBRA_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
if(UMBRA_FUZZ)
  # Every undefined behaviour stops the run, except float-cast-overflow, which is recoverable so that
  # tests/fuzz/ubsan-suppressions.txt can name the one in CGAL's OFF scanner (scripts/fuzz.sh). -O1 and line
  # tables only: ASan's own advice, and half the compile time of -O2 -g on a 2-core CI machine.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fsanitize-recover=float-cast-overflow -O1 -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()
# The ThreadSanitizer build (make tsan): every library, tool and unit test instrumented for data races (a
# vector<bool> written from parallel tasks once dropped a source view at random). TSan cannot see through
# Debian's uninstrumented TBB, so this build compiles umbra's TBB calls against tests/tsan (the same subset of
# TBB's interface over std::thread, mutexes and condition variables, which TSan follows). -O1 with line tables.
option(UMBRA_TSAN "Build with ThreadSanitizer (needs clang)" OFF)
if(UMBRA_TSAN)
  if(UMBRA_FUZZ)
    message(FATAL_ERROR "UMBRA_TSAN and UMBRA_FUZZ cannot be combined (ThreadSanitizer excludes AddressSanitizer)")
  endif()
  add_compile_options(-fsanitize=thread -O1 -gline-tables-only)
  add_link_options(-fsanitize=thread)
  include_directories(BEFORE ${CMAKE_SOURCE_DIR}/tests/tsan)
endif()
# Rebuilds on a 2-core machine are mostly recompiles of unchanged files: let ccache serve them where it is installed.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
# Without ccache (a clean machine, CI), Eigen, JSON and Catch2 would be parsed again in every file: precompile
# them. With ccache they are left out, since ccache cannot cache what a precompiled header builds.
if(CCACHE_PROGRAM)
  set(precompiled_default OFF)
else()
  set(precompiled_default ON)
endif()
option(UMBRA_PRECOMPILED_HEADERS "Precompile the heaviest headers" ${precompiled_default})
# One precompiled header for every library and executable of umbra: umbra_core makes it, every other target
# reuses it (umbra_use_precompiled). umbra_core has the fewest definitions, and GCC refuses a header made with
# macros its user lacks; one header per library cost 10-20 s each. Both compilers also refuse a header made
# with -fPIC in a file compiled without it, so every target that takes it is compiled position-independent.
# CLI11 is not in it: a tool's compile time was CLI11's code generation (about 146 kB of it in each tool's
# object), not its parsing, so only tools/common/command.cpp compiles CLI11 and the tools see its facade.
function(umbra_use_precompiled target)
  if(NOT UMBRA_PRECOMPILED_HEADERS)
    return()
  endif()
  if(target STREQUAL "umbra_core")
    target_precompile_headers(umbra_core PRIVATE <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <string> <vector>)
  else()
    target_precompile_headers(${target} REUSE_FROM umbra_core)
  endif()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    target_compile_options(${target} PRIVATE -fPIC)  # CMake's own property would give -fPIE
  else()
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
endfunction()

list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(CGAL REQUIRED)
find_package(GeographicLib REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(TIFF REQUIRED)
find_package(Ceres 2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

# The real scenes live beside the project; tests that need them skip when absent.
set(UMBRA_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of real test scenes")

add_subdirectory(lib)
add_subdirectory(tools)
add_subdirectory(samples)
add_subdirectory(benchmarks)
add_subdirectory(algorithms)

# Our own switch: BUILD_TESTING gets forced OFF in the cache by one of the packages' config files.
option(UMBRA_TESTS "Build the tests" ON)
if(UMBRA_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
