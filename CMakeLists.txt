cmake_minimum_required(VERSION 3.25)
# C as well as CXX: VTK 9.1's config needs MPI::MPI_C (docs/build-notes.md, "VTK 9.1").
project(patina VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(PATINA_BUILD_VIEWER "VTK viewer, renders and .vtp export" ON)
option(PATINA_BUILD_TESTS "GoogleTest suites" ON)
option(PATINA_BUILD_BENCH "benchmarks" ON)
option(PATINA_SANITIZE "address + undefined sanitizers" OFF)
if(PATINA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer harnesses tests/fuzz/fuzz_*.cpp (clang only; scripts/fuzz.sh builds them in build-fuzz/)
option(PATINA_FUZZ "coverage-guided fuzzing harnesses (clang, libFuzzer + ASan + UBSan)" OFF)
if(PATINA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PATINA_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(embree 3 REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# OpenImageIO's CMake config references files Debian does not ship (docs/build-notes.md).
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# OpenSubdiv's CMake config references a static library Debian does not ship.
find_library(OSD_CPU osdCPU REQUIRED)
find_path(OSD_INCLUDE opensubdiv/far/topologyRefiner.h REQUIRED)
add_library(patina_osd INTERFACE)
target_link_libraries(patina_osd INTERFACE ${OSD_CPU})
target_include_directories(patina_osd SYSTEM INTERFACE ${OSD_INCLUDE})

set(PATINA_WARNINGS -Wall -Wextra -Wno-unused-parameter -Wno-deprecated-declarations)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 warns about `"literal" + std::string` (its own inlined memcpy, GCC bug 105329)
  list(APPEND PATINA_WARNINGS -Wno-restrict)
endif()

# --- framework: domain-agnostic runtime (no geometry, no VTK) ---------------------------
file(GLOB PATINA_FRAMEWORK_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/framework/*.cpp)
add_library(patina_framework STATIC ${PATINA_FRAMEWORK_SOURCES})
target_include_directories(patina_framework PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(patina_framework PRIVATE ${PATINA_WARNINGS})
target_link_libraries(patina_framework
  PUBLIC nlohmann_json::nlohmann_json TBB::tbb
  PRIVATE yaml-cpp PkgConfig::XXHASH ${CMAKE_DL_LIBS})
target_compile_definitions(patina_framework PRIVATE PATINA_VERSION="${PROJECT_VERSION}")

# --- geometry: the value types and partition helpers every stage shares -------------------
# (nodes/geometry/ includes nothing from the stages above it; tests/framework/layering_test.cpp checks)
file(GLOB PATINA_GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/nodes/geometry/*.cpp)
add_library(patina_geometry STATIC ${PATINA_GEOMETRY_SOURCES})
target_compile_options(patina_geometry PRIVATE ${PATINA_WARNINGS})
target_compile_definitions(patina_geometry PUBLIC _USE_MATH_DEFINES)
target_link_libraries(patina_geometry PUBLIC patina_framework OpenMeshCore Eigen3::Eigen TBB::tbb)

# --- nodes: one folder per stage of the method (docs/architecture.md) ---------------------
set(PATINA_STAGES io segmentation domain multires paint metrics)
set(PATINA_NODES_GLOBS ${CMAKE_SOURCE_DIR}/nodes/*.cpp)
foreach(stage ${PATINA_STAGES})
  list(APPEND PATINA_NODES_GLOBS ${CMAKE_SOURCE_DIR}/nodes/${stage}/*.cpp)
endforeach()
file(GLOB PATINA_NODES_SOURCES CONFIGURE_DEPENDS ${PATINA_NODES_GLOBS})
add_library(patina_nodes STATIC ${PATINA_NODES_SOURCES})
# OpenMesh's PropertyT<Vec3uc>::push_back, inlined into the mesh reader and writer, trips GCC's
# -Wmaybe-uninitialized on a value-initialised temporary inside OpenMesh's header.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_SOURCE_DIR}/nodes/io/mesh_io.cpp ${CMAKE_SOURCE_DIR}/nodes/io/mesh_write.cpp
    PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
target_compile_options(patina_nodes PRIVATE ${PATINA_WARNINGS})
target_link_libraries(patina_nodes
  PUBLIC patina_geometry patina_framework OpenMeshCore Eigen3::Eigen TBB::tbb
  PRIVATE patina_osd embree)

# OpenImageIO is loaded on the first image read/write (framework/plugin.h): linked directly it
# adds ~250 shared libraries and ~0.5 s to every start of every program.
add_library(patina_image_oiio MODULE ${CMAKE_SOURCE_DIR}/nodes/io/plugins/image_oiio.cpp)
target_include_directories(patina_image_oiio PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_options(patina_image_oiio PRIVATE ${PATINA_WARNINGS} -fvisibility=hidden)
target_link_libraries(patina_image_oiio PRIVATE PkgConfig::OIIO)
set_target_properties(patina_image_oiio PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(patina_nodes patina_image_oiio)

# --- viewer: VTK lives here only ---------------------------------------------------------
if(PATINA_BUILD_VIEWER)
  find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel CommonColor FiltersCore
    FiltersSources FiltersGeneral FiltersModeling RenderingCore RenderingOpenGL2
    RenderingFreeType RenderingAnnotation InteractionStyle IOXML IOImage IOPLY)
  file(GLOB PATINA_VIEWER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/viewer/*.cpp)
  add_library(patina_viewer STATIC ${PATINA_VIEWER_SOURCES})
  target_compile_options(patina_viewer PRIVATE ${PATINA_WARNINGS})
  target_link_libraries(patina_viewer PUBLIC patina_nodes PRIVATE ${VTK_LIBRARIES})
  target_compile_definitions(patina_viewer PUBLIC PATINA_HAVE_VIEWER=1)
  vtk_module_autoinit(TARGETS patina_viewer MODULES ${VTK_LIBRARIES})
endif()

# --- the patina command ------------------------------------------------------------------
file(GLOB PATINA_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/app/*.cpp)
# `patina` has no VTK (fast start); `patina-view`, the same program with the viewer, runs the
# commands that draw or write .vtp (patina hands them over, app/main.cpp).
add_executable(patina ${PATINA_APP_SOURCES})
target_compile_options(patina PRIVATE ${PATINA_WARNINGS})
target_link_libraries(patina PRIVATE patina_nodes CLI11::CLI11)
if(PATINA_BUILD_VIEWER)
  add_executable(patina-view ${PATINA_APP_SOURCES})
  target_compile_options(patina-view PRIVATE ${PATINA_WARNINGS})
  target_link_libraries(patina-view PRIVATE patina_nodes patina_viewer CLI11::CLI11)
  target_compile_definitions(patina PRIVATE PATINA_VIEWER_EXE="patina-view")
  add_dependencies(patina patina-view)
endif()

# --- the Python module `patina` (python/, docs/python.md) ---------------------------------
option(PATINA_BUILD_PYTHON "the Python module (pybind11), into build/python" ON)
if(PATINA_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# --- fuzzing: one libFuzzer executable per harness (tests/fuzz/fuzz_target.h) -------------
file(GLOB PATINA_FUZZ_HARNESSES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_*.cpp)
list(FILTER PATINA_FUZZ_HARNESSES EXCLUDE REGEX "fuzz_(support|replay_test)\\.cpp$")
if(PATINA_FUZZ)
  # the readers and the nodes and value types the harnesses register (tests/fuzz/fuzz_support.cpp),
  # without the geometry kernels: instrumented builds are slow
  add_library(patina_fuzz_readers STATIC ${PATINA_FRAMEWORK_SOURCES}
    ${CMAKE_SOURCE_DIR}/nodes/io/mesh_io.cpp ${CMAKE_SOURCE_DIR}/nodes/io/mesh_repair.cpp
    ${CMAKE_SOURCE_DIR}/nodes/io/mesh_write.cpp ${CMAKE_SOURCE_DIR}/nodes/io/mesh_file_checks.cpp
    ${CMAKE_SOURCE_DIR}/nodes/io/image_io.cpp ${CMAKE_SOURCE_DIR}/nodes/geometry/types.cpp
    ${CMAKE_SOURCE_DIR}/nodes/io/load_constraints.cpp ${CMAKE_SOURCE_DIR}/nodes/segmentation/detect_features.cpp
    ${CMAKE_SOURCE_DIR}/nodes/multires/surface_io.cpp ${CMAKE_SOURCE_DIR}/nodes/multires/analysis.cpp
    ${CMAKE_SOURCE_DIR}/nodes/metrics/mesh_measures.cpp ${CMAKE_SOURCE_DIR}/nodes/io/load_mesh.cpp
    ${CMAKE_SOURCE_DIR}/nodes/io/save_mesh.cpp ${CMAKE_SOURCE_DIR}/nodes/segmentation/smooth_normals.cpp
    ${CMAKE_SOURCE_DIR}/nodes/geometry/domain_types.cpp
    ${CMAKE_SOURCE_DIR}/nodes/geometry/constraints.cpp ${CMAKE_SOURCE_DIR}/nodes/io/exporters.cpp)
  target_include_directories(patina_fuzz_readers PUBLIC ${CMAKE_SOURCE_DIR})
  target_compile_definitions(patina_fuzz_readers PUBLIC _USE_MATH_DEFINES PRIVATE PATINA_VERSION="${PROJECT_VERSION}")
  target_link_libraries(patina_fuzz_readers PUBLIC nlohmann_json::nlohmann_json TBB::tbb OpenMeshCore Eigen3::Eigen
    yaml-cpp PkgConfig::XXHASH ${CMAKE_DL_LIBS} PRIVATE patina_osd)
  add_dependencies(patina_fuzz_readers patina_image_oiio)
  foreach(src ${PATINA_FUZZ_HARNESSES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src} ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_support.cpp)
    target_compile_definitions(${name} PRIVATE PATINA_FUZZ_LIBFUZZER=1)
    target_link_libraries(${name} PRIVATE patina_fuzz_readers)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# --- tests: one executable per *_test.cpp ------------------------------------------------
if(PATINA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB PATINA_FIXTURE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fixtures/*.cpp)
  add_library(patina_fixtures STATIC ${PATINA_FIXTURE_SOURCES} ${CMAKE_SOURCE_DIR}/tests/fixtures/empty.cpp)
  # LD_PRELOAD shim for the fault tests: writes under one folder fail as on a full or
  # read-only file system (tests/fixtures/shim/fail_writes.c)
  add_library(patina_fail_writes MODULE ${CMAKE_SOURCE_DIR}/tests/fixtures/shim/fail_writes.c)
  target_link_libraries(patina_fail_writes PRIVATE ${CMAKE_DL_LIBS})
  target_link_libraries(patina_fixtures PUBLIC patina_nodes GTest::gtest)
  add_dependencies(patina_fixtures patina_fail_writes)
  target_compile_definitions(patina_fixtures PUBLIC
    PATINA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    PATINA_BINARY="$<TARGET_FILE:patina>"
    PATINA_FAIL_WRITES_SHIM="$<TARGET_FILE:patina_fail_writes>")
  foreach(suite framework nodes graphs viewer)
    file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${suite}/*_test.cpp)
    foreach(src ${tests})
      get_filename_component(name ${src} NAME_WE)
      set(target ${suite}_${name})
      add_executable(${target} ${src})
      target_compile_options(${target} PRIVATE ${PATINA_WARNINGS})
      target_link_libraries(${target} PRIVATE patina_fixtures GTest::gtest_main)
      if(suite STREQUAL "viewer" OR suite STREQUAL "graphs")
        if(PATINA_BUILD_VIEWER)
          target_link_libraries(${target} PRIVATE patina_viewer ${VTK_LIBRARIES})
          target_compile_definitions(${target} PRIVATE PATINA_TEST_HAVE_VIEWER=1)
        endif()
      endif()
      add_dependencies(${target} patina)
      gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${suite}/"
        PROPERTIES LABELS ${suite} DISCOVERY_TIMEOUT 60)
    endforeach()
  endforeach()
  # the fuzz harnesses' bodies replaying the committed corpora and regressions, no libFuzzer
  add_executable(fuzz_replay_test ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_replay_test.cpp
    ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_support.cpp ${PATINA_FUZZ_HARNESSES})
  target_compile_options(fuzz_replay_test PRIVATE ${PATINA_WARNINGS})
  target_link_libraries(fuzz_replay_test PRIVATE patina_fixtures GTest::gtest_main)
  add_dependencies(fuzz_replay_test patina)
  gtest_discover_tests(fuzz_replay_test DISCOVERY_MODE PRE_TEST TEST_PREFIX "fuzz/"
    PROPERTIES LABELS fuzz DISCOVERY_TIMEOUT 60)
  # the Python module's tests (pytest); without the module they fail, naming what is missing
  if(PATINA_BUILD_PYTHON AND PATINA_PYTHON_BUILT)
    add_test(NAME python/pytest COMMAND ${PATINA_PYTHON_EXE} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python)
    set_tests_properties(python/pytest PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PATINA_BINARY=$<TARGET_FILE:patina>;MPLBACKEND=Agg")
  else()
    add_test(NAME python/pytest COMMAND ${CMAKE_COMMAND} -P ${CMAKE_SOURCE_DIR}/python/not_built.cmake)
    set_tests_properties(python/pytest PROPERTIES LABELS python)
  endif()
endif()

# --- benchmarks (not tests) --------------------------------------------------------------
if(PATINA_BUILD_BENCH)
  find_package(benchmark QUIET)
  file(GLOB PATINA_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*_bench.cpp)
  # the benchmarks build their meshes with the tests' fixtures (tests/fixtures/meshes.h)
  if(benchmark_FOUND AND TARGET patina_fixtures)
    foreach(src ${PATINA_BENCH_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      target_link_libraries(${name} PRIVATE patina_fixtures patina_nodes benchmark::benchmark)
      target_compile_definitions(${name} PRIVATE PATINA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    endforeach()
    # the editor's full frame (offscreen VTK render): only with the viewer
    if(PATINA_BUILD_VIEWER AND EXISTS ${CMAKE_SOURCE_DIR}/bench/edit_frame_bench.cpp)
      target_link_libraries(edit_frame_bench PRIVATE patina_viewer ${VTK_LIBRARIES})
    elseif(TARGET edit_frame_bench)
      set_target_properties(edit_frame_bench PROPERTIES EXCLUDE_FROM_ALL ON)
    endif()
  endif()
endif()

# --- optional comparison with CGAL's Variational Shape Approximation (libcgal-dev) --------
if(PATINA_BUILD_BENCH)
  find_package(CGAL QUIET)
  if(CGAL_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/bench/cgal_vsa_compare.cpp)
    add_executable(cgal_vsa_compare ${CMAKE_SOURCE_DIR}/bench/cgal_vsa_compare.cpp)
    target_link_libraries(cgal_vsa_compare PRIVATE patina_nodes CGAL::CGAL)
    target_compile_definitions(cgal_vsa_compare PRIVATE PATINA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endif()
  if(CGAL_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/bench/hausdorff_floor.cpp)
    add_executable(hausdorff_floor ${CMAKE_SOURCE_DIR}/bench/hausdorff_floor.cpp)
    target_link_libraries(hausdorff_floor PRIVATE patina_nodes CGAL::CGAL)
    target_compile_definitions(hausdorff_floor PRIVATE PATINA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endif()
endif()
