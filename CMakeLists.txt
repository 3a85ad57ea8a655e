cmake_minimum_required(VERSION 3.20)
project(kettle VERSION 0.6.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(KETTLE_BUILD_TESTS "Build the test suite" ON)
option(KETTLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(KETTLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCL REQUIRED)
# Debian 12's OpenImageIO CMake config points at /usr/include/opencv4 unless OpenCV's headers are
# installed too; find the library directly instead of pulling OpenCV in.
find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h REQUIRED)
find_library(OIIO_LIBRARY OpenImageIO REQUIRED)
find_library(OIIO_UTIL_LIBRARY OpenImageIO_Util REQUIRED)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)
# OpenVDB (density grids of media): Debian ships its FindOpenVDB.cmake (and the FindTBB, FindBlosc,
# ... it uses) outside CMake's search path. Added for this one call only, so those modules do not
# shadow CMake's own for any later find_package.
set(KETTLE_SAVED_MODULE_PATH ${CMAKE_MODULE_PATH})
list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED COMPONENTS openvdb)
set(CMAKE_MODULE_PATH ${KETTLE_SAVED_MODULE_PATH})

# --- OpenCL sources, embedded at build time --------------------------------------------------
# Every file under src/cl/ is embedded under its path relative to src/cl/. The runtime resolves
# #include itself and inserts #line markers, so compiler errors name the real file and line.
file(GLOB_RECURSE KETTLE_CL_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/cl/*.cl ${PROJECT_SOURCE_DIR}/src/cl/*.h)
set(KETTLE_EMBEDDED_CPP ${PROJECT_BINARY_DIR}/generated/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${KETTLE_EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/src/cl -DOUT=${KETTLE_EMBEDDED_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${KETTLE_CL_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL sources")

# --- Scene description: parser, PLY, spectra (no OpenCL) --------------------------------------
file(GLOB KETTLE_SCENE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/host/scene/*.cpp
     ${PROJECT_SOURCE_DIR}/src/host/media/*.cpp)
add_library(kettle_scene STATIC ${KETTLE_SCENE_SOURCES})
target_include_directories(kettle_scene PUBLIC ${PROJECT_SOURCE_DIR}/src/host ${PROJECT_SOURCE_DIR}/src/cl)
target_include_directories(kettle_scene SYSTEM PRIVATE ${OIIO_INCLUDE_DIR})
target_link_libraries(kettle_scene PUBLIC glm::glm ${OIIO_LIBRARY} ${OIIO_UTIL_LIBRARY} OpenVDB::openvdb)
target_compile_options(kettle_scene PRIVATE -Wall -Wextra)

# --- Everything else on the host --------------------------------------------------------------
file(GLOB KETTLE_CORE_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/host/cl/*.cpp
     ${PROJECT_SOURCE_DIR}/src/host/accel/*.cpp
     ${PROJECT_SOURCE_DIR}/src/host/render/*.cpp
     ${PROJECT_SOURCE_DIR}/src/host/bench/*.cpp
     ${PROJECT_SOURCE_DIR}/src/host/glints/*.cpp
     ${PROJECT_SOURCE_DIR}/src/host/reference/*.cpp
     ${PROJECT_SOURCE_DIR}/src/host/util/*.cpp)
add_library(kettle_core STATIC ${KETTLE_CORE_SOURCES} ${KETTLE_EMBEDDED_CPP})
target_include_directories(kettle_core PUBLIC ${PROJECT_SOURCE_DIR}/src/host ${PROJECT_SOURCE_DIR}/src/cl)
target_include_directories(kettle_core SYSTEM PRIVATE ${OIIO_INCLUDE_DIR})
target_compile_definitions(kettle_core PUBLIC
  CL_TARGET_OPENCL_VERSION=120
  KETTLE_CL_SOURCE_DIR="${PROJECT_SOURCE_DIR}/src/cl"
  KETTLE_DEFAULT_KERNEL_CACHE="${PROJECT_BINARY_DIR}/kernel-cache")
target_link_libraries(kettle_core PUBLIC kettle_scene OpenCL::OpenCL
                      embree Threads::Threads)
target_compile_options(kettle_core PRIVATE -Wall -Wextra)

# The version partial films record and `kettle merge` compares (src/host/cli/version.h), written
# at every build (only rewritten when it changes), so a commit or an edit shows without re-running cmake.
set(KETTLE_VERSION_CPP ${PROJECT_BINARY_DIR}/generated/version.cpp)
add_custom_target(kettle_version
  COMMAND ${CMAKE_COMMAND} -DVERSION=${PROJECT_VERSION} -DROOT=${PROJECT_SOURCE_DIR} -DOUT=${KETTLE_VERSION_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${KETTLE_VERSION_CPP}
  COMMENT "Version string"
  VERBATIM)

add_executable(kettle ${PROJECT_SOURCE_DIR}/src/host/cli/main.cpp ${KETTLE_VERSION_CPP})
add_dependencies(kettle kettle_version)
if(KETTLE_SANITIZE)
  target_sources(kettle PRIVATE ${PROJECT_SOURCE_DIR}/tests/sanitizers/sanitizer_defaults.cpp)
endif()
target_link_libraries(kettle PRIVATE kettle_core CLI11::CLI11)
target_compile_options(kettle PRIVATE -Wall -Wextra)

if(KETTLE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB KETTLE_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*.cpp)
  add_executable(kettle_tests ${KETTLE_TEST_SOURCES})
  if(KETTLE_SANITIZE)
    target_sources(kettle_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sanitizers/sanitizer_defaults.cpp)
  endif()
  target_link_libraries(kettle_tests PRIVATE kettle_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(kettle_tests PRIVATE
    KETTLE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    KETTLE_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    KETTLE_BINARY="$<TARGET_FILE:kettle>")
  add_dependencies(kettle_tests kettle)
  # Scene-description tests need no OpenCL device: a separate binary, fast to build and run.
  file(GLOB KETTLE_SCENE_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/scene/*.cpp)
  include(GoogleTest)
  if(KETTLE_SCENE_TEST_SOURCES)
    add_executable(kettle_scene_tests ${KETTLE_SCENE_TEST_SOURCES})
    target_link_libraries(kettle_scene_tests PRIVATE kettle_scene GTest::gtest GTest::gtest_main)
    target_compile_definitions(kettle_scene_tests PRIVATE
      KETTLE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
      KETTLE_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
    gtest_discover_tests(kettle_scene_tests DISCOVERY_TIMEOUT 60)
  endif()
  # A bounded fuzz run of the scene parser and the PLY reader (libFuzzer, clang, own build folder).
  add_test(NAME Fuzz.SceneParserAndPlyReader30s COMMAND ${PROJECT_SOURCE_DIR}/tests/fuzz/run_fuzzers.sh 30)
  set_tests_properties(Fuzz.SceneParserAndPlyReader30s PROPERTIES TIMEOUT 900)
  # Oclgrind guard (tests/oclgrind): small launches of every test/probe kernel and a tiny render
  # under Oclgrind's memory, race and API checks; skipped (77) when oclgrind is not installed.
  add_executable(kettle_oclgrind_cases ${PROJECT_SOURCE_DIR}/tests/oclgrind/kernel_cases.cpp)
  target_link_libraries(kettle_oclgrind_cases PRIVATE kettle_core)
  add_dependencies(kettle_oclgrind_cases kettle)
  add_test(NAME Oclgrind.KernelsAndTinyRender
           COMMAND ${PROJECT_SOURCE_DIR}/tests/oclgrind/run_oclgrind.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(Oclgrind.KernelsAndTinyRender PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  # Sharded renders through a real one-machine Slurm (tests/slurm): scripts/slurm/render-array.sh,
  # kettle render --samples, kettle merge; skipped (77) without slurm-wlm and munge, or as non-root.
  add_test(NAME Slurm.ShardedRenderArrayAndMerge
           COMMAND ${PROJECT_SOURCE_DIR}/tests/slurm/slurm_test.sh $<TARGET_FILE:kettle> ${PROJECT_SOURCE_DIR})
  set_tests_properties(Slurm.ShardedRenderArrayAndMerge PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77
                       ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/kernel-cache")
  gtest_discover_tests(kettle_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/kernel-cache")
endif()
