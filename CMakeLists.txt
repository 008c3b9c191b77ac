cmake_minimum_required(VERSION 3.20)
project(multilift VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MULTILIFT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MULTILIFT_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# Boost.Math's TOMS 748 root finder locates cable events (header-only, inside src/).
find_package(Boost 1.74 REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)

# Code for the CPU that builds it (AVX2, FMA, ...). Off by default: the portable build
# runs on any x86-64 and gives the same numbers everywhere; with it the compiler fuses
# a*b + c into one rounding, so trajectories differ from the portable build's in the last
# bits (every test still holds: its tolerances are far above rounding).
option(MULTILIFT_NATIVE "Build for this machine's CPU (-march=native)" OFF)
if(MULTILIFT_NATIVE)
  add_compile_options(-march=native)
endif()

# `make sanitize` (docs/hardening.md): everything built with clang's AddressSanitizer and
# UndefinedBehaviorSanitizer at -O1, any finding fatal, with the coverage hooks libFuzzer
# needs on the code that reads input, so that the tests and the fuzz targets of fuzz/
# share one build. The runtime is
# the shared one, so that Python can preload it for the extension module and the
# programs the tests start load the same copy.
option(MULTILIFT_SANITIZE "Build with ASan and UBSan (clang) and the libFuzzer targets" OFF)
set(MULTILIFT_SANITIZER_ENV "")
if(MULTILIFT_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MULTILIFT_SANITIZE needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libclang_rt.asan-x86_64.so
                  OUTPUT_VARIABLE MULTILIFT_ASAN_RUNTIME OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT EXISTS "${MULTILIFT_ASAN_RUNTIME}")
    message(FATAL_ERROR "clang's sanitizer runtime is missing (Debian: libclang-rt-14-dev)")
  endif()
  get_filename_component(_asan_dir "${MULTILIFT_ASAN_RUNTIME}" DIRECTORY)
  set(_sanitize -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all)
  add_compile_options(${_sanitize} -fno-omit-frame-pointer -O1 -g)
  add_link_options(${_sanitize} -shared-libsan "LINKER:-rpath,${_asan_dir}")
  # Python is not linked with the runtime: it is preloaded; CPython's own allocations at
  # exit are not this project's leaks.
  set(MULTILIFT_SANITIZER_ENV "LD_PRELOAD=${MULTILIFT_ASAN_RUNTIME}"
      "ASAN_OPTIONS=detect_leaks=0" "MULTILIFT_SANITIZED=1")
endif()

# Every source under src/ (a new integrator, controller or disturbance is a new file
# there and needs no change here).
file(GLOB_RECURSE MULTILIFT_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(multilift ${MULTILIFT_SOURCES})
add_library(multilift::multilift ALIAS multilift)
target_include_directories(multilift PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# The command line is linked statically (MULTILIFT_STATIC_CLI): a process then starts
# without the dynamic loader's symbol lookups, about 3 ms of the paper run's 60 and of
# every run a sweep starts (README, "make bench"). Off in the sanitizer build, whose
# runtime is shared.
if(MULTILIFT_SANITIZE)
  set(_static_cli_default OFF)
else()
  set(_static_cli_default ON)
endif()
option(MULTILIFT_STATIC_CLI "Link the command line statically (glibc, libstdc++, yaml-cpp)"
       ${_static_cli_default})
if(MULTILIFT_STATIC_CLI)
  find_library(MULTILIFT_YAML_CPP_STATIC NAMES libyaml-cpp.a)
  if(NOT MULTILIFT_YAML_CPP_STATIC)
    message(FATAL_ERROR "MULTILIFT_STATIC_CLI needs yaml-cpp's static library libyaml-cpp.a "
                        "(Debian: libyaml-cpp-dev); or configure with -DMULTILIFT_STATIC_CLI=OFF")
  endif()
  set(_yaml_cpp_static ${MULTILIFT_YAML_CPP_STATIC})
else()
  set(_yaml_cpp_static "")
endif()
# A program with the property MULTILIFT_STATIC_LINK (the command line) takes yaml-cpp's
# archive, every other one the shared library.
target_link_libraries(multilift PUBLIC Eigen3::Eigen PRIVATE
  $<IF:$<BOOL:$<TARGET_PROPERTY:MULTILIFT_STATIC_LINK>>,${_yaml_cpp_static},yaml-cpp>
  nlohmann_json::nlohmann_json Threads::Threads $<BUILD_INTERFACE:Boost::headers>)
if(MULTILIFT_SANITIZE)
  # Coverage for libFuzzer where input is read (scenario and sweep files, the field
  # lists); the physics is left without it, which would slow the tests tenfold.
  file(GLOB_RECURSE _read_input CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/io/*.cpp
       ${PROJECT_SOURCE_DIR}/src/sweep/*.cpp ${PROJECT_SOURCE_DIR}/src/spec/*.cpp
       ${PROJECT_SOURCE_DIR}/src/sim/scenario*.cpp)
  set(MULTILIFT_FUZZ_COVERAGE -fsanitize=fuzzer-no-link
      -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/fuzz/coverage-ignorelist.txt)
  set_source_files_properties(${_read_input} PROPERTIES COMPILE_OPTIONS "${MULTILIFT_FUZZ_COVERAGE}")
endif()
set_target_properties(multilift PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Figures and the replay page are made by the Python package in python/multilift
# from the run folder; the replay page is a template bundled from viewer/ with npm.
set(MULTILIFT_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with numpy and matplotlib")
set(MULTILIFT_REPLAY_TEMPLATE ${CMAKE_BINARY_DIR}/viewer/replay-template.html)
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  file(GLOB MULTILIFT_VIEWER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/viewer/src/*)
  add_custom_command(OUTPUT ${MULTILIFT_REPLAY_TEMPLATE}
    COMMAND ${PROJECT_SOURCE_DIR}/viewer/build.sh ${MULTILIFT_REPLAY_TEMPLATE}
    DEPENDS ${MULTILIFT_VIEWER_SOURCES} ${PROJECT_SOURCE_DIR}/viewer/build.mjs
            ${PROJECT_SOURCE_DIR}/viewer/package.json ${PROJECT_SOURCE_DIR}/viewer/package-lock.json
    COMMENT "Bundling the replay viewer" VERBATIM)
  add_custom_target(viewer ALL DEPENDS ${MULTILIFT_REPLAY_TEMPLATE})
else()
  message(WARNING "node not found: the replay page (replay.html) will not be built")
endif()

# `cmake --install build --prefix P` puts the Python package in P/<this> (Debian's layout).
set(MULTILIFT_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the multilift Python package, relative to the prefix")
# The command line finds the package and the replay template next to itself, in the
# installed tree or in the build tree (apps/report.cpp), never at a path of this build,
# so that an installed tree can be moved; here the build tree gets its link to the
# package sources.
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/python ${CMAKE_BINARY_DIR}/python-package SYMBOLIC)

add_executable(multilift_cli apps/multilift.cpp apps/report.cpp apps/sweep_command.cpp
  apps/interrupt.cpp)
set_target_properties(multilift_cli PROPERTIES OUTPUT_NAME multilift)
target_link_libraries(multilift_cli PRIVATE multilift CLI11::CLI11)
if(MULTILIFT_STATIC_CLI)
  set_target_properties(multilift_cli PROPERTIES MULTILIFT_STATIC_LINK ON)
  target_link_options(multilift_cli PRIVATE -static)
endif()
target_compile_definitions(multilift_cli PRIVATE
  MULTILIFT_PYTHON="${MULTILIFT_PYTHON}"
  MULTILIFT_PYTHON_INSTALL_DIR="${MULTILIFT_PYTHON_INSTALL_DIR}")
if(MULTILIFT_SANITIZE)
  # The Python children of a sanitized command line (figures, replay, sweeps) import the
  # sanitized extension module, which needs the runtime preloaded, as the tests do.
  target_compile_definitions(multilift_cli PRIVATE
    MULTILIFT_CHILD_PRELOAD="${MULTILIFT_ASAN_RUNTIME}")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS multilift EXPORT multiliftTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS multilift_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(NODE_EXECUTABLE)
  install(FILES ${MULTILIFT_REPLAY_TEMPLATE} DESTINATION ${CMAKE_INSTALL_DATADIR}/multilift)
endif()
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT multiliftTargets NAMESPACE multilift:: FILE multiliftTargets.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/multilift)
configure_package_config_file(cmake/multiliftConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/multiliftConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/multilift)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/multiliftConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/multiliftConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/multiliftConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/multilift)
# The build tree is a package too: find_package(multilift) with multilift_DIR (or
# CMAKE_PREFIX_PATH) set to it uses the library as built, headers from the source tree,
# without installing (its config above includes these targets from beside it).
export(EXPORT multiliftTargets NAMESPACE multilift::
  FILE ${CMAKE_CURRENT_BINARY_DIR}/multiliftTargets.cmake)

add_subdirectory(fuzz)
if(MULTILIFT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MULTILIFT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The Python package: the extension multilift._multilift and its tests (python/CMakeLists.txt).
option(MULTILIFT_BUILD_PYTHON "Build the Python module multilift._multilift (pybind11)" ON)
if(MULTILIFT_BUILD_PYTHON)
  add_subdirectory(python)
endif()
