# aerowatch: thin CLI over aerowatch_core. Every src/cmd_*.cpp registers one subcommand.
# It links the headless render target (libOSMesa) for `report`; never libGL.
file(GLOB AW_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(aerowatch main.cpp command.cpp ${AW_CLI_SOURCES})
target_link_libraries(aerowatch PRIVATE aerowatch_core aerowatch_ui_osmesa CLI11::CLI11 aw_warnings)
set_target_properties(aerowatch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# aerowatch-gui: the window (GLFW + libGL), exec'd by `aerowatch gui` from beside aerowatch.
if(AW_BUILD_GUI)
  add_executable(aerowatch-gui gui_main.cpp command.cpp)
  target_link_libraries(aerowatch-gui PRIVATE aerowatch_ui_glfw CLI11::CLI11 aw_warnings)
  set_target_properties(aerowatch-gui PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  add_dependencies(aerowatch aerowatch-gui)
  install(TARGETS aerowatch-gui RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(TARGETS aerowatch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
