# The generator of the project's own sample scene (the README demo runs on its output).
add_executable(umbra-make-sample make_sample_scene.cpp)
target_link_libraries(umbra-make-sample PRIVATE umbra_toolkit umbra_raycast umbra_io)
umbra_use_precompiled(umbra-make-sample)

# The scene of the light reference (issue 14): what scripts/blender/render_light_reference.py renders.
add_executable(umbra-make-light-scene make_light_scene.cpp light_scene.cpp light_scene_family.cpp)
target_link_libraries(umbra-make-light-scene PRIVATE umbra_toolkit umbra_io umbra_plan)
umbra_use_precompiled(umbra-make-light-scene)
