find_package(benchmark REQUIRED)
foreach(b step control realism sweep env qp versus_plain)
  add_executable(bench_${b} bench_${b}.cpp)
  target_link_libraries(bench_${b} PRIVATE multilift benchmark::benchmark)
  target_compile_definitions(bench_${b} PRIVATE MULTILIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The yardstick of bench_versus_plain: a plain scalar C step of the same model, a file
# outside the project (PLAIN_STEP). It is compiled by the library's compiler with the
# library's options (build type, MULTILIFT_NATIVE, CMAKE_CXX_FLAGS): its C is also C++, and
# so both meet the same code generator with the same flags.
set(PLAIN_STEP "" CACHE FILEPATH
    "A plain scalar C step of the model that bench_versus_plain compares the integrators with")
if(PLAIN_STEP AND EXISTS "${PLAIN_STEP}")
  get_filename_component(_plain "${PLAIN_STEP}" ABSOLUTE)
  set_source_files_properties(plain_reference.c PROPERTIES LANGUAGE CXX OBJECT_DEPENDS "${_plain}")
  target_sources(bench_versus_plain PRIVATE plain_reference.c)
  target_compile_definitions(bench_versus_plain PRIVATE PLAIN_STEP_SOURCE="${_plain}"
                             MULTILIFT_PLAIN_STEP)
  message(STATUS "bench_versus_plain: the plain step of ${_plain}")
else()
  message(STATUS "bench_versus_plain: no PLAIN_STEP; the integrators run without the plain step")
endif()
