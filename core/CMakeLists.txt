# aerowatch_core: video, features, homography, detection, tracking, evaluation, synthetic scenes.
# OpenCV, Eigen and FFmpeg only: never a GL, GLFW, ImGui or OSMesa header, and its modules
# (first-level folders) include only modules below them (the order is in tests/layering_test).
# Nothing here knows where the source tree is: assets are found at run time (common/assets.hpp).
file(GLOB_RECURSE AW_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(aerowatch_core STATIC ${AW_CORE_SOURCES})
target_include_directories(aerowatch_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(aerowatch_core PUBLIC AW_VERSION="${PROJECT_VERSION}")
target_link_libraries(aerowatch_core
  PUBLIC ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::FFMPEG aw_warnings)
target_include_directories(aerowatch_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The warp's vector paths must give cv::warpPerspective's bytes: no a * b + c contracted into one
# rounding where a function's target (AVX-512F) has FMA.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/detect/perspective_warp.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
