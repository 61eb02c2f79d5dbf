# Benchmarks print numbers (JSON lines); they are built with everything and run by `make bench`, never timed by tests.
add_executable(umbra-bench bench_core.cpp bench_render.cpp bench_sensor.cpp bench_solvers.cpp)
target_link_libraries(umbra-bench PRIVATE umbra_toolkit umbra_raycast umbra_synth)
umbra_use_precompiled(umbra-bench)

# umbra's ray stages against a minimal Embree + TBB loop on the same scene (reference_loop.cpp).
add_executable(umbra-bench-speed bench_speed.cpp speed_scenes.cpp reference_loop.cpp)
target_link_libraries(umbra-bench-speed PRIVATE umbra_toolkit umbra_raycast umbra_synth umbra_shadow embree TBB::tbb)
umbra_use_precompiled(umbra-bench-speed)
