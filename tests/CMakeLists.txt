# Every tests/*_test.cpp is one GoogleTest executable, its tests discovered by ctest.
find_package(GTest REQUIRED)
# xvfb-run, when present, lets the window test open the real GLFW window without a display.
find_program(AW_XVFB_RUN xvfb-run)
if(NOT AW_XVFB_RUN)
  set(AW_XVFB_RUN "")
endif()
include(GoogleTest)

add_library(aw_test_support STATIC test_support.cpp)
target_link_libraries(aw_test_support PUBLIC aerowatch_core GTest::gtest aw_warnings)
# The paths reach only the sources that use them, so other test objects do not depend on them.
set(AW_TEST_PATH_DEFINITIONS
  AW_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  AW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AW_BINARY="$<TARGET_FILE:aerowatch>"
  AW_XVFB_RUN="${AW_XVFB_RUN}")
target_compile_definitions(aw_test_support PRIVATE ${AW_TEST_PATH_DEFINITIONS})
set_source_files_properties(bad_inputs_test.cpp endurance_memory_test.cpp gui_window_test.cpp
                            report_cli_test.cpp ui_app_test.cpp
  PROPERTIES COMPILE_DEFINITIONS "${AW_TEST_PATH_DEFINITIONS}")
# install_test installs this build into a temporary prefix and runs the installed tool.
set_source_files_properties(install_test.cpp PROPERTIES COMPILE_DEFINITIONS
  "${AW_TEST_PATH_DEFINITIONS};AW_CMAKE_COMMAND=\"${CMAKE_COMMAND}\";AW_CPACK_COMMAND=\"${CMAKE_CPACK_COMMAND}\";AW_BUILD_DIR=\"${PROJECT_BINARY_DIR}\"")

file(GLOB AW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${AW_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE aw_test_support GTest::gtest_main aw_warnings)
  # ui_*_test, report_*_test: the real views, rendered headless through OSMesa (never libGL).
  if(name MATCHES "^(ui|report)_")
    target_link_libraries(${name} PRIVATE aerowatch_ui_osmesa)
  endif()
  add_dependencies(${name} aerowatch)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()
add_subdirectory(bench)
