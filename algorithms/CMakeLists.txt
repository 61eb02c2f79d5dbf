# Algorithms under test: programs umbra scores, not part of umbra. They use no umbra library, so the evaluation
# loop treats them as it treats any user's command.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_executable(sgbm-disparity sgbm_disparity.cpp)
target_link_libraries(sgbm-disparity PRIVATE ${OpenCV_LIBS} CLI11::CLI11)
target_include_directories(sgbm-disparity PRIVATE ${OpenCV_INCLUDE_DIRS})
add_executable(shadow-threshold shadow_threshold.cpp)
target_link_libraries(shadow-threshold PRIVATE ${OpenCV_LIBS} CLI11::CLI11)
target_include_directories(shadow-threshold PRIVATE ${OpenCV_INCLUDE_DIRS})
