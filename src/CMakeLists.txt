# aerowatch: thin CLI over aerowatch_core. Every src/cmd_*.cpp registers one subcommand.
file(GLOB AW_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(aerowatch main.cpp command.cpp ${AW_CLI_SOURCES})
target_link_libraries(aerowatch PRIVATE aerowatch_core CLI11::CLI11 aw_warnings)
set_target_properties(aerowatch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
