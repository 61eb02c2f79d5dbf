# One static library per concept; each names what it stands on.
function(umbra_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(umbra_${name} STATIC ${ARG_SOURCES})
  target_include_directories(umbra_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(umbra_${name} PUBLIC ${ARG_DEPS})
  set_target_properties(umbra_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  umbra_use_precompiled(umbra_${name})
endfunction()

umbra_library(core
  SOURCES core/error.cpp core/atomic_file.cpp core/output_names.cpp core/input_files.cpp core/memory_budget.cpp core/progress.cpp core/json_reader.cpp core/mask.cpp
          core/binary_file.cpp core/pixel_allocator.cpp
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json TBB::tbb PkgConfig::XXHASH)
umbra_library(geo
  SOURCES geo/frame.cpp geo/crs.cpp geo/geotiff.cpp geo/up_estimate.cpp
  DEPS umbra_core umbra_camera umbra_mesh umbra_io ${GeographicLib_LIBRARIES} geotiff TIFF::TIFF)
target_include_directories(umbra_geo PUBLIC ${GeographicLib_INCLUDE_DIRS})
umbra_library(camera
  SOURCES camera/distortion.cpp camera/camera.cpp camera/rpc.cpp camera/focal_plane.cpp
  DEPS umbra_core)
umbra_library(io
  SOURCES io/colmap_model.cpp io/colmap_binary.cpp io/colmap_text.cpp io/reprojection.cpp io/views.cpp io/image.cpp io/tiff_writer.cpp
  DEPS umbra_camera OpenImageIO::OpenImageIO TIFF::TIFF)
umbra_library(mesh
  SOURCES mesh/mesh.cpp mesh/mesh_file_check.cpp mesh/mesh_import.cpp mesh/mesh_repair.cpp mesh/mesh_export.cpp mesh/mesh_support.cpp mesh/shapes.cpp
  DEPS umbra_core OpenMeshCore CGAL::CGAL TBB::tbb)
umbra_library(platform
  SOURCES platform/trajectory.cpp platform/platform_errors.cpp platform/platform_file.cpp
  DEPS umbra_core umbra_geo umbra_sun)
umbra_library(sensor
  SOURCES sensor/sensor.cpp sensor/view_sensor.cpp sensor/platform_sensor.cpp sensor/rpc_fit.cpp sensor/ray_height.cpp sensor/rpc_import.cpp
  DEPS umbra_camera umbra_geo umbra_io umbra_platform)
umbra_library(plan
  SOURCES plan/acquisition.cpp plan/flight_lines.cpp plan/orbit_passes.cpp
  DEPS umbra_io umbra_sensor)
umbra_library(calibration
  SOURCES calibration/pushbroom_fit.cpp calibration/frame_sensor.cpp
  DEPS umbra_sensor Ceres::ceres)
umbra_library(raycast
  SOURCES raycast/scene.cpp raycast/item_buffer.cpp raycast/item_buffer_cache.cpp
  DEPS umbra_sensor umbra_mesh embree TBB::tbb PkgConfig::XXHASH)
umbra_library(register
  SOURCES register/edges.cpp register/registration.cpp register/model_alignment.cpp register/keypoint_transfer.cpp register/edge_alignment.cpp register/mesh_bundle.cpp register/multi_view.cpp register/model_to_mesh.cpp register/view_score.cpp register/predicted_edges.cpp register/shading_alignment.cpp register/view_shift.cpp
  DEPS umbra_raycast umbra_io umbra_sensor umbra_shadow umbra_sun Ceres::ceres)
umbra_library(ortho
  SOURCES ortho/ortho.cpp ortho/ortho_job.cpp
  DEPS umbra_raycast umbra_geo umbra_io umbra_sensor)
umbra_library(dsm
  SOURCES dsm/dsm_raster.cpp dsm/holes.cpp dsm/grid_mesh.cpp dsm/simplify.cpp dsm/import_dsm.cpp
  DEPS umbra_raycast umbra_geo umbra_io OpenMeshCore OpenMeshTools)
umbra_library(sun
  SOURCES sun/sun.cpp sun/acquisition_time.cpp
  DEPS umbra_geo erfa)
umbra_library(shadow
  SOURCES shadow/shadow_buffer.cpp shadow/sun_disc.cpp shadow/shadow_check.cpp shadow/sun_from_shadows.cpp shadow/sun_from_shading.cpp shadow/shadow_pairs.cpp
  DEPS umbra_raycast)
umbra_library(light
  SOURCES light/light.cpp light/fit.cpp light/surface_grid.cpp light/sky_field.cpp light/sky_field_cache.cpp light/interreflection.cpp
          light/environment.cpp light/scene_fit.cpp light/white_level.cpp light/wall_pairs.cpp light/scene_albedo.cpp
  DEPS umbra_shadow)
umbra_library(synth
  SOURCES synth/sources.cpp synth/source_image.cpp synth/selection.cpp synth/render.cpp synth/compare.cpp synth/outputs.cpp synth/render_job.cpp synth/ground_truth_points.cpp synth/pair_truth.cpp synth/sensor_noise.cpp
  DEPS umbra_light umbra_shadow umbra_raycast umbra_geo)
umbra_library(triangulate
  SOURCES triangulate/disparity_points.cpp
  DEPS umbra_sensor TBB::tbb)
umbra_library(eval
  SOURCES eval/disparity_score.cpp eval/dsm_score.cpp eval/shadow_score.cpp eval/error_map.cpp eval/light_score.cpp
  DEPS umbra_core umbra_shadow)
umbra_library(dataset
  SOURCES dataset/settings.cpp dataset/layout.cpp
  DEPS umbra_io)
umbra_library(report
  SOURCES report/run_report.cpp report/thumbnails.cpp
  DEPS umbra_io umbra_geo)
