# The generator of the project's own sample scene (the README demo runs on its output).
add_executable(umbra-make-sample make_sample_scene.cpp)
target_link_libraries(umbra-make-sample PRIVATE umbra_toolkit umbra_raycast umbra_io)
umbra_use_precompiled(umbra-make-sample)
