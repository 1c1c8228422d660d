# ui/: the analysis tool's views (Dear ImGui only) and their two render targets.
#
#   aerowatch_ui         views, UI state, commands, key bindings, the pipeline worker. ImGui and
#                        aerowatch_core only: no gl* call, no GL library (texture upload goes
#                        through ui/render_target.hpp).
#   aerowatch_ui_osmesa  the headless target (OSMesa, llvmpipe) + ImGui's opengl2 backend. Links
#                        libOSMesa, never libGL: goes into `aerowatch` (report) and the ui tests.
#   aerowatch_ui_glfw    the window target (GLFW + libGL) + ImGui's glfw/opengl2 backends. Goes
#                        only into `aerowatch-gui`.
# libGL and libOSMesa must never meet in one binary: their gl* names collide silently.
find_package(Threads REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

file(GLOB AW_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER AW_UI_SOURCES EXCLUDE REGEX "(osmesa_target|glfw_target|gl_common)\\.cpp$")
add_library(aerowatch_ui STATIC ${AW_UI_SOURCES})
target_link_libraries(aerowatch_ui PUBLIC aerowatch_core PkgConfig::IMGUI Threads::Threads
                                   PRIVATE aw_warnings)

add_library(aerowatch_ui_osmesa STATIC osmesa_target.cpp gl_common.cpp)
target_link_libraries(aerowatch_ui_osmesa PUBLIC aerowatch_ui PkgConfig::IMGUI PkgConfig::OSMESA
                                          PRIVATE aw_warnings)

if(AW_BUILD_GUI)
  find_package(glfw3 3.3 REQUIRED)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL)
  add_library(aerowatch_ui_glfw STATIC glfw_target.cpp gl_common.cpp)
  target_link_libraries(aerowatch_ui_glfw PUBLIC aerowatch_ui PkgConfig::IMGUI glfw OpenGL::GL
                                          PRIVATE aw_warnings)
endif()
