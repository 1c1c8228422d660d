# Every tests/*_test.cpp is one GoogleTest executable, its tests discovered by ctest.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(aw_test_support STATIC test_support.cpp)
target_link_libraries(aw_test_support PUBLIC aerowatch_core GTest::gtest aw_warnings)
target_compile_definitions(aw_test_support PUBLIC
  AW_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  AW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  AW_BINARY="$<TARGET_FILE:aerowatch>")

file(GLOB AW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${AW_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE aw_test_support GTest::gtest_main aw_warnings)
  add_dependencies(${name} aerowatch)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()
add_subdirectory(bench)
