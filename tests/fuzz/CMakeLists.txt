# libFuzzer targets (clang only; preset `fuzz`). Each fuzz_*.cpp is one target fed with
# tests/fuzz/corpus/<name>/; scripts/fuzz.sh runs them for a fixed time.
file(GLOB AW_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${AW_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE aerowatch_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
