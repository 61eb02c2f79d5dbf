include(Catch)

# The Catch2 tests are one executable (umbra_tests; ctest still lists every test case): the framework, Eigen and
# JSON headers are parsed once per build instead of once per file of tests (a precompiled header), and one link
# replaces forty. umbra_test(NAME SOURCES ... DEPS ...) adds a file of tests and the libraries it needs.
set_property(GLOBAL PROPERTY UMBRA_TEST_SOURCES)
set_property(GLOBAL PROPERTY UMBRA_TEST_DEPS)
function(umbra_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set_property(GLOBAL APPEND PROPERTY UMBRA_TEST_SOURCES ${ARG_SOURCES})
  set_property(GLOBAL APPEND PROPERTY UMBRA_TEST_DEPS ${ARG_DEPS})
endfunction()

umbra_test(test_camera SOURCES camera/test_camera.cpp DEPS umbra_camera)
umbra_test(test_rpc SOURCES camera/test_rpc.cpp DEPS umbra_camera)
umbra_test(test_colmap_model SOURCES io/test_colmap_model.cpp io/test_view_paths.cpp DEPS umbra_io)
umbra_test(test_mesh SOURCES mesh/test_mesh.cpp DEPS umbra_mesh)
umbra_test(test_shapes SOURCES mesh/test_shapes.cpp DEPS umbra_mesh)
umbra_test(test_item_buffer SOURCES raycast/test_item_buffer.cpp DEPS umbra_raycast)
umbra_test(test_item_buffer_cache SOURCES raycast/test_item_buffer_cache.cpp DEPS umbra_raycast umbra_mesh)
umbra_test(test_frame SOURCES geo/test_frame.cpp DEPS umbra_geo)
umbra_test(test_geotiff SOURCES geo/test_geotiff.cpp DEPS umbra_geo)

add_test(NAME tools_end_to_end
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_tools.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/test-scratch/tools)
umbra_test(test_model_alignment SOURCES register/test_model_alignment.cpp DEPS umbra_register)
umbra_test(test_mesh_bundle SOURCES register/test_mesh_bundle.cpp DEPS umbra_register)
# The benchmarks must keep running: tool_examples runs their --help examples (umbra-bench --reference-k 2
# --repeat 1 among them; the numbers are not checked there: timings belong to `make bench`).
umbra_test(test_ortho SOURCES ortho/test_ortho.cpp DEPS umbra_ortho)
umbra_test(test_dsm SOURCES dsm/test_grid_mesh.cpp dsm/test_simplify.cpp dsm/test_import_dsm.cpp DEPS umbra_dsm umbra_ortho)
umbra_test(test_sun SOURCES sun/test_sun.cpp sun/test_acquisition_time.cpp DEPS umbra_sun umbra_geo)
umbra_test(test_shadow_buffer SOURCES shadow/test_shadow_buffer.cpp DEPS umbra_shadow)
umbra_test(test_light SOURCES light/test_light.cpp light/test_sky_field.cpp light/test_white_level.cpp DEPS umbra_light)
# The light model against Blender's path tracer (tests/data/light-reference, rendered by
# scripts/blender/render_light_reference.py from the scene umbra-make-light-scene writes).
add_test(NAME light_reference
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/light/test_light_reference.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_BINARY_DIR}/test-scratch/light-reference ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/test-scratch/examples/root/demo-out/light)
# The light model on a held-out scene of the family (tests/data/light-family/1001), with the tools' defaults.
add_test(NAME light_family
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/light/test_light_family.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_BINARY_DIR}/test-scratch/light-family ${CMAKE_SOURCE_DIR})
add_test(NAME giza_pipeline
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_giza.sh ${CMAKE_BINARY_DIR} ${UMBRA_DATA_DIR}
                 ${CMAKE_BINARY_DIR}/test-scratch/giza ${CMAKE_SOURCE_DIR})
set_tests_properties(giza_pipeline PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
add_test(NAME s2p_pair_registration
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_s2p_pair.sh ${CMAKE_BINARY_DIR} ${UMBRA_DATA_DIR}
                 ${CMAKE_BINARY_DIR}/test-scratch/s2p-pair)
set_tests_properties(s2p_pair_registration PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
add_test(NAME sceaux_registration
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_sceaux.sh ${CMAKE_BINARY_DIR} ${UMBRA_DATA_DIR}
                 ${CMAKE_BINARY_DIR}/test-scratch/sceaux ${CMAKE_SOURCE_DIR})
set_tests_properties(sceaux_registration PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
umbra_test(test_render SOURCES synth/test_render.cpp synth/test_source_image.cpp DEPS umbra_synth)
umbra_test(test_compare SOURCES synth/test_compare.cpp DEPS umbra_synth)
umbra_test(test_selection SOURCES synth/test_selection.cpp synth/test_texture_filter.cpp DEPS umbra_synth)
umbra_test(test_edges SOURCES register/test_edges.cpp DEPS umbra_register)
umbra_test(test_multi_view SOURCES register/test_multi_view.cpp register/test_shading_edges.cpp DEPS umbra_register umbra_dsm umbra_shadow)
umbra_test(test_view_score SOURCES register/test_view_score.cpp DEPS umbra_register)
umbra_test(test_shadow_pairs SOURCES shadow/test_shadow_pairs.cpp DEPS umbra_shadow)
umbra_test(test_json_reader SOURCES core/test_json_reader.cpp core/test_pixel_allocator.cpp DEPS umbra_core)
add_test(NAME tool_examples
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_examples.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/test-scratch/examples
                 ${CMAKE_SOURCE_DIR} ${UMBRA_DATA_DIR})
# The demo tool_examples runs holds the light reference's pipeline at the same settings: light_reference reads
# it instead of running it again (a minute of CPU).
set_tests_properties(tool_examples PROPERTIES FIXTURES_SETUP demo_outputs)
set_tests_properties(light_reference PROPERTIES FIXTURES_REQUIRED demo_outputs)
umbra_test(test_trajectory SOURCES platform/test_trajectory.cpp DEPS umbra_platform)
umbra_test(test_platform_sensor SOURCES sensor/test_platform_sensor.cpp DEPS umbra_sensor)
umbra_test(test_pushbroom_fit SOURCES calibration/test_pushbroom_fit.cpp DEPS umbra_calibration)
umbra_test(test_pushbroom_render SOURCES synth/test_pushbroom_render.cpp DEPS umbra_synth)
umbra_test(test_flight_lines SOURCES plan/test_flight_lines.cpp DEPS umbra_plan)
umbra_test(test_orbit_passes SOURCES plan/test_orbit_passes.cpp DEPS umbra_plan)
umbra_test(test_acquisition SOURCES plan/test_acquisition.cpp DEPS umbra_plan umbra_synth)
umbra_test(test_disparity_points SOURCES triangulate/test_disparity_points.cpp DEPS umbra_triangulate umbra_ortho umbra_plan umbra_synth)
umbra_test(test_scores SOURCES eval/test_scores.cpp DEPS umbra_eval)
umbra_test(test_sensor_noise SOURCES synth/test_sensor_noise.cpp DEPS umbra_synth)
add_test(NAME dataset_under_slurm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_slurm.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/test-scratch/slurm
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(dataset_under_slurm PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
umbra_test(test_hostile_data SOURCES extreme/test_hostile_data.cpp DEPS umbra_io umbra_geo umbra_raycast umbra_sun)
umbra_test(test_extreme_numerics SOURCES extreme/test_extreme_numerics.cpp DEPS umbra_synth)
add_test(NAME faults
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/extreme/test_faults.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/test-scratch/faults ${CMAKE_SOURCE_DIR})
add_test(NAME hostile_inputs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/extreme/test_hostile_inputs.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/test-scratch/hostile)
add_test(NAME output_safety
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/extreme/test_output_safety.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/test-scratch/output-safety)

# The fuzz harnesses (tests/fuzz): under libFuzzer in the fuzz build (make fuzz); in every other build each one
# replays its corpus and the inputs that once broke it (regressions), as a test.
set(UMBRA_FUZZ_HARNESSES mesh colmap json_files rpc time sensor_files)
set(fuzz_deps_mesh umbra_mesh)
set(fuzz_deps_colmap umbra_io)
set(fuzz_deps_json_files umbra_io umbra_geo umbra_light)
set(fuzz_deps_rpc umbra_camera umbra_geo)
set(fuzz_deps_time umbra_sun)
set(fuzz_deps_sensor_files umbra_camera umbra_platform umbra_dataset umbra_shadow umbra_mesh umbra_raycast)
foreach(h ${UMBRA_FUZZ_HARNESSES})
  if(UMBRA_FUZZ)
    add_executable(fuzz_${h} fuzz/fuzz_${h}.cpp)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${h} fuzz/fuzz_${h}.cpp fuzz/replay_main.cpp)
    add_test(NAME fuzz_replay_${h}
             COMMAND fuzz_${h} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${h} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${h})
  endif()
  target_link_libraries(fuzz_${h} PRIVATE ${fuzz_deps_${h}})
  target_include_directories(fuzz_${h} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
  umbra_use_precompiled(fuzz_${h})
endforeach()

get_property(test_sources GLOBAL PROPERTY UMBRA_TEST_SOURCES)
get_property(test_deps GLOBAL PROPERTY UMBRA_TEST_DEPS)
list(REMOVE_DUPLICATES test_deps)
add_executable(umbra_tests test_main.cpp ${test_sources})
target_link_libraries(umbra_tests PRIVATE ${test_deps} Catch2::Catch2)
target_include_directories(umbra_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(umbra_tests PRIVATE UMBRA_DATA_DIR="${UMBRA_DATA_DIR}" UMBRA_BINARY_DIR="${CMAKE_BINARY_DIR}")
if(UMBRA_PRECOMPILED_HEADERS)
  target_precompile_headers(umbra_tests PRIVATE <catch2/catch.hpp> <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp>)
  set_source_files_properties(test_main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)  # it defines Catch's main
endif()
# One CTest test per file of tests (unit:FILE), not per test case: each process start loads Debian's OpenImageIO
# and the 250 libraries it needs (0.25 s; 0.4 s under a sanitizer), which was a third of the unit tests' time.
# Catch2 names the failing cases in the output. A file whose cases are all left out fails (--warn NoTests). The
# cases tagged [slow] (over 40 s each under the sanitizers) and [fork] (ThreadSanitizer cannot follow a fork)
# stay one test each, labelled unit-slow and unit-fork so the sanitizer runs can leave them out (-LE). No
# skip expression on the files: a file with one case needing the real data still runs all its others.
# Files whose cases take over a minute together under the sanitizers stay case by case: as one test each they
# ran last and alone (test_sky_field 82 s, test_shading_edges 80 s under ASan on CI's 2 cores).
set(UMBRA_TESTS_CASE_BY_CASE test_sky_field test_shading_edges test_render)
set(case_by_case_spec)
foreach(source ${test_sources})
  get_filename_component(stem ${source} NAME_WE)
  if(stem IN_LIST UMBRA_TESTS_CASE_BY_CASE)
    list(APPEND case_by_case_spec "[#${stem}]~[slow]~[fork]")
    continue()
  endif()
  add_test(NAME unit:${stem} COMMAND umbra_tests --filenames-as-tags --warn NoTests "[#${stem}]~[slow]~[fork]")
  set_tests_properties(unit:${stem} PROPERTIES LABELS unit)
endforeach()
string(JOIN "," case_by_case_spec ${case_by_case_spec})
catch_discover_tests(umbra_tests TEST_SPEC --filenames-as-tags "${case_by_case_spec}"
                     PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:" LABELS unit)
catch_discover_tests(umbra_tests TEST_SPEC "[slow]" PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:" LABELS unit-slow)
catch_discover_tests(umbra_tests TEST_SPEC "[fork]" PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:" LABELS unit-fork)

# Without a previous run's timings (a clean CI checkout) ctest starts tests in the order they are declared: the
# real-data pipelines (5-6 min each) would start last and run alone. Their cost puts them first.
set_tests_properties(sceaux_registration giza_pipeline PROPERTIES COST 1000)
set_tests_properties(tool_examples faults tools_end_to_end hostile_inputs s2p_pair_registration PROPERTIES COST 100)
