cmake_minimum_required(VERSION 3.25)
project(aerowatch VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AW_BUILD_TESTS "Build the GoogleTest suites" ON)
option(AW_BUILD_GUI "Build the GLFW window executable aerowatch-gui" ON)
option(AW_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)

# Warnings on for our own code; third-party headers come in as SYSTEM includes.
add_library(aw_warnings INTERFACE)
target_compile_options(aw_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                             -Wold-style-cast -Wcast-align -Woverloaded-virtual)
# Header macros such as CV_Assert expand __FILE__; the executables name no build machine's path.
add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=)
if(AW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AW_FUZZ needs clang (use the fuzz preset)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video calib3d imgcodecs videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)

include(GNUInstallDirs)
add_subdirectory(core)
add_subdirectory(ui)
add_subdirectory(src)

# Assets are found at run time (core/common/assets.hpp): installed under share/aerowatch/assets,
# and in the build folder through a link at the same place relative to the executables.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/aerowatch)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/assets ${PROJECT_BINARY_DIR}/share/aerowatch/assets SYMBOLIC)
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/aerowatch/assets)

# `cpack -G DEB` in the build folder: a Debian package of the two executables and the assets.
set(CPACK_PACKAGE_NAME aerowatch)
set(CPACK_PACKAGE_VENDOR "aerowatch")
set(CPACK_PACKAGE_CONTACT "aerowatch maintainers <aerowatch@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "finds approaching aircraft in on-board video and shows why")
set(CPACK_PACKAGE_INSTALL_DIRECTORY aerowatch)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The shared libraries the executables link (OpenCV, FFmpeg, GLFW, OSMesa, ...) become the
# package's Depends through dpkg-shlibdeps.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)

if(AW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AW_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
