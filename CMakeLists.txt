cmake_minimum_required(VERSION 3.20)
project(veggie_world C)

# Options: zero surprises, everything named.
option(VW_WERROR "Treat warnings as errors (CI)" OFF)
option(VW_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(VW_TSAN "Build with ThreadSanitizer" OFF)
option(VW_FUZZ "Build the libFuzzer targets (needs clang: CC=clang)" OFF)
set(VW_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Real datasets for the second test tier")
# Test timeouts are multiplied by this (the valgrind build, `make test-valgrind`, runs ~30x slower).
set(VW_TEST_TIMEOUT_SCALE 1 CACHE STRING "Factor on every test's timeout")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g")

add_compile_options(-Wall -Wextra -Wshadow -Wno-unused-parameter -Wvla -march=x86-64-v2)
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
if(VW_WERROR)
  add_compile_options(-Werror)
endif()
if(VW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VW_TSAN)
  add_compile_options(-fsanitize=thread -g)
  add_link_options(-fsanitize=thread)
endif()

if(VW_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(GIF REQUIRED)
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)

# The core library: every stage of the pipeline. The CLI, tests and benchmarks link it.
# Every src/<stage>/*.c but the CLI's.
file(GLOB_RECURSE VW_CORE_SOURCES CONFIGURE_DEPENDS src/*.c)
list(FILTER VW_CORE_SOURCES EXCLUDE REGEX "/src/(cli|view)/")
add_library(vwcore STATIC ${VW_CORE_SOURCES})
# Adam's update loop vectorises only without errno on sqrtf (the same bits: sqrt is exact-rounded).
set_source_files_properties(src/train/adam.c PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# The per-Gaussian kernels' per-lane square roots become vector instructions only without errno.
set_source_files_properties(src/splat/project_forward.c src/splat/project_backward.c src/splat/sh_forward.c
  src/splat/sh_backward.c PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# The loss's x86-64-v3 clone and the compositing kernels' x86-64-v3 builds fuse multiply-adds (FMA);
# the SSE and AVX2 code has none to fuse.
set_source_files_properties(src/train/loss.c src/splat/raster_composite_forward.c
  src/splat/raster_composite_backward.c PROPERTIES COMPILE_OPTIONS -ffp-contract=fast)
# The compositing kernels' x86-64-v3 builds (raster_composite.h picks one at run time).
set_source_files_properties(src/splat/raster_composite_forward_v3.c src/splat/raster_composite_backward_v3.c
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast;-march=x86-64-v3")
target_include_directories(vwcore PUBLIC src)
target_link_libraries(vwcore PUBLIC PkgConfig::CJSON PkgConfig::STB PkgConfig::ASSIMP embree GIF::GIF Threads::Threads m)

# The web viewer's server (libmicrohttpd), apart so that only the CLI and its tests link it.
file(GLOB VW_VIEW_SOURCES CONFIGURE_DEPENDS src/view/*.c)
add_library(vwview STATIC ${VW_VIEW_SOURCES})
target_link_libraries(vwview PUBLIC vwcore PkgConfig::MHD)

# The viewer's page: web/*.{html,js,css} and the few files it uses from web/node_modules (npm ci,
# which `make` runs), copied into the build's web/ folder that `veggie view` serves.
set(VW_WEB_DIR ${CMAKE_BINARY_DIR}/web)
file(GLOB VW_WEB_PAGE CONFIGURE_DEPENDS web/*.html web/*.js web/*.css)
set(VW_WEB_LIBS
  three/build/three.module.js three/build/three.core.js three/LICENSE
  three/examples/jsm/controls/OrbitControls.js three/examples/jsm/loaders/GLTFLoader.js
  three/examples/jsm/utils/BufferGeometryUtils.js three/examples/jsm/utils/SkeletonUtils.js
  @mkkellogg/gaussian-splats-3d/build/gaussian-splats-3d.module.js @mkkellogg/gaussian-splats-3d/LICENSE)
set(VW_WEB_OUT "")
foreach(f ${VW_WEB_PAGE})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${VW_WEB_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${VW_WEB_DIR}/${name}
    DEPENDS ${f} VERBATIM)
  list(APPEND VW_WEB_OUT ${VW_WEB_DIR}/${name})
endforeach()
if(EXISTS ${CMAKE_SOURCE_DIR}/web/node_modules/three/package.json)
  foreach(f ${VW_WEB_LIBS})
    string(REPLACE "@mkkellogg/gaussian-splats-3d/build/" "gaussian-splats-3d/" out ${f})
    string(REPLACE "@mkkellogg/" "" out ${out})
    add_custom_command(OUTPUT ${VW_WEB_DIR}/lib/${out}
      COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/web/node_modules/${f} ${VW_WEB_DIR}/lib/${out}
      DEPENDS ${CMAKE_SOURCE_DIR}/web/node_modules/${f} VERBATIM)
    list(APPEND VW_WEB_OUT ${VW_WEB_DIR}/lib/${out})
  endforeach()
else()
  message(STATUS "web/node_modules is missing: veggie view needs its JavaScript (make, or npm ci in web/)")
endif()
add_custom_target(web ALL DEPENDS ${VW_WEB_OUT})

file(GLOB VW_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.c)
add_executable(veggie ${VW_CLI_SOURCES})
target_link_libraries(veggie PRIVATE vwcore vwview)
target_compile_definitions(veggie PRIVATE VW_WEB_DIR="${VW_WEB_DIR}")
add_dependencies(veggie web)

# Tests: one executable per module, tests/test_<module>.c, registered by one helper with a timeout.
# tests/data/test_<name>.c is the second tier: it reads ../shared/data and is only registered when
# that folder exists.
enable_testing()
function(vw_add_test source timeout labels)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source} tests/vw_test.c)
  target_include_directories(${name} PRIVATE tests)
  target_link_libraries(${name} PRIVATE vwcore)
  if(name MATCHES "^test_view")
    target_link_libraries(${name} PRIVATE vwview)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  math(EXPR timeout "${timeout} * ${VW_TEST_TIMEOUT_SCALE}")
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout} LABELS "${labels}"
    ENVIRONMENT "VW_DATA=${VW_SHARED_DATA};VW_VEGGIE=$<TARGET_FILE:veggie>;VW_SOURCE=${CMAKE_SOURCE_DIR};VW_WEB_DIR=${VW_WEB_DIR}"
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()

file(GLOB VW_TESTS CONFIGURE_DEPENDS tests/test_*.c)
foreach(t ${VW_TESTS})
  get_filename_component(name ${t} NAME_WE)
  set(timeout 300)
  set(labels "unit")
  # Tests whose name ends in _slow train or render for real: longer timeout, skipped under ASan.
  if(name MATCHES "_slow$")
    set(timeout 900)
    set(labels "slow")
  endif()
  vw_add_test(${t} ${timeout} "${labels}")
endforeach()

if(EXISTS "${VW_SHARED_DATA}")
  file(GLOB VW_DATA_TESTS CONFIGURE_DEPENDS tests/data/test_*.c)
  foreach(t ${VW_DATA_TESTS})
    vw_add_test(${t} 900 "data")
  endforeach()
endif()

file(GLOB VW_BENCHES CONFIGURE_DEPENDS bench/bench_*.c)
foreach(b ${VW_BENCHES})
  get_filename_component(name ${b} NAME_WE)
  add_executable(${name} ${b})
  target_link_libraries(${name} PRIVATE vwcore)
endforeach()

# Fuzzing: fuzz/fuzz_<reader>.c are libFuzzer targets (built with -DVW_FUZZ=ON, see tools/fuzz.sh).
# In every build each target is also linked with fuzz/replay_main.c and replays the inputs kept in
# fuzz/regressions/<reader>/ as a test, so whatever a fuzzer once found stays fixed.
file(GLOB VW_FUZZERS CONFIGURE_DEPENDS fuzz/fuzz_*.c)
foreach(f ${VW_FUZZERS})
  get_filename_component(name ${f} NAME_WE)
  string(REPLACE "fuzz_" "" reader ${name})
  add_executable(replay_${reader} ${f} fuzz/replay_main.c)
  target_include_directories(replay_${reader} PRIVATE fuzz)
  target_link_libraries(replay_${reader} PRIVATE vwcore)
  add_test(NAME replay_${reader} COMMAND replay_${reader} ${CMAKE_SOURCE_DIR}/fuzz/regressions/${reader})
  set_tests_properties(replay_${reader} PROPERTIES TIMEOUT 120 LABELS "unit"
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/fuzz/lsan.supp;ASAN_OPTIONS=fast_unwind_on_malloc=0")
  if(VW_FUZZ)
    add_executable(${name} ${f})
    target_include_directories(${name} PRIVATE fuzz)
    target_link_libraries(${name} PRIVATE vwcore)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
