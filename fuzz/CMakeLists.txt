# The fuzz harness (harness.hpp), for the regression test of tests/ and for the libFuzzer
# targets, which exist in the sanitizer build only (`make sanitize`, `make fuzz`;
# docs/hardening.md).
add_library(multilift_fuzz_harness STATIC harness.cpp)
target_link_libraries(multilift_fuzz_harness PUBLIC multilift)
target_include_directories(multilift_fuzz_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(multilift_fuzz_harness PRIVATE
  MULTILIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(MULTILIFT_SANITIZE)
  target_compile_options(multilift_fuzz_harness PRIVATE ${MULTILIFT_FUZZ_COVERAGE})
  foreach(t scenario:scenario_text set:set_assignments sweep:sweep_text)
    string(REPLACE ":" ";" _pair ${t})
    list(GET _pair 0 _name)
    list(GET _pair 1 _check)
    add_executable(fuzz_${_name} fuzz_target.cpp)
    target_compile_definitions(fuzz_${_name} PRIVATE MULTILIFT_FUZZ_CHECK=${_check})
    target_link_libraries(fuzz_${_name} PRIVATE multilift_fuzz_harness)
    target_link_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
