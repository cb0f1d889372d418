cmake_minimum_required(VERSION 3.20)
project(set_mpi VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SET_BUILD_TESTS "Build the unit and MPI tests" ON)
option(SET_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(SET_WITH_EMBREE "Build set_peers, the comparison against Embree 3 (tools/peers), where Embree 3 is found" ON)
option(SET_NATIVE "Compile for the build machine's CPU (-march=native; off: a binary for any x86-64)" ON)

find_package(MPI REQUIRED COMPONENTS CXX)
find_package(glm REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Threads REQUIRED)

# Warnings and optimisation as usage requirements, so every target gets the same.
add_library(set_flags INTERFACE)
target_compile_options(set_flags INTERFACE -Wall -Wextra)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  target_compile_options(set_flags INTERFACE -O3)
endif()
# Floating-point expressions as written, never fused into multiply-adds: the SIMD reading of
# four faces must compute what reading each alone computes (set/brick_walk.h), whatever
# instructions the target CPU offers.
target_compile_options(set_flags INTERFACE -ffp-contract=off)
# The build machine's instructions make the SET walk 7-11% faster here (docs/performance.md,
# session 7). A binary built so may not run on an older CPU: build with -DSET_NATIVE=OFF for
# cluster nodes unlike the machine that compiles (docs/cluster.md).
set(SET_ARCH "")
if(SET_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SET_HAS_MARCH_NATIVE)
  if(SET_HAS_MARCH_NATIVE)
    target_compile_options(set_flags INTERFACE -march=native)
    set(SET_ARCH ", -march=native")
  endif()
endif()
# DCHECKs (common/util/check.h) are compiled in a Debug or sanitizer build, or on request.
option(SET_DCHECK "Compile the DCHECK invariant checks (on by default in Debug and SET_SANITIZE builds)" OFF)
if(SET_DCHECK OR SET_SANITIZE OR CMAKE_BUILD_TYPE STREQUAL "Debug")
  target_compile_definitions(set_flags INTERFACE SET_DCHECK)
endif()
if(SET_SANITIZE)
  target_compile_options(set_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(set_flags INTERFACE -fsanitize=address,undefined)
endif()

# The commit the binary is built from, read at every build (cmake/git_commit.cmake).
set(SET_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(set_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUT=${SET_GENERATED_DIR}/set_git_commit.h -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${SET_GENERATED_DIR}/set_git_commit.h
  COMMENT "Reading the git commit")

# The geometry and rendering core: never includes <mpi.h>. Every include names its folder from
# src/ ("common/set/tracer.h"), so src/ is the one include directory exported.
file(GLOB_RECURSE SET_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/common/*.cpp)
add_library(set_common STATIC ${SET_COMMON_SOURCES})
target_include_directories(set_common PUBLIC ${CMAKE_SOURCE_DIR}/src ${SET_GENERATED_DIR})
add_dependencies(set_common set_git_commit)
target_compile_definitions(set_common PUBLIC
  GLM_FORCE_XYZW_ONLY
  SET_VERSION="${PROJECT_VERSION}"
  SET_BUILD_TYPE="${CMAKE_BUILD_TYPE}${SET_ARCH}")
target_link_libraries(set_common
  PUBLIC set_flags glm::glm Threads::Threads
  PRIVATE OpenEXR::OpenEXR PNG::PNG tinyobjloader::tinyobjloader_double)

# The distributed protocol that needs no MPI (wire structs, router, hypercube, rank layout,
# slice storage, remote walk, iPSC model): one-process tests drive it over queues.
file(GLOB SET_DIST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/dist/*.cpp)
add_library(set_dist STATIC ${SET_DIST_SOURCES})
target_link_libraries(set_dist PUBLIC set_common)

# The roles of the distributed run (host, PU, AU), over a Transport: no MPI either, so the
# protocols also run in one process inside unit tests.
file(GLOB SET_ROLE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/host/*.cpp
  ${CMAKE_SOURCE_DIR}/src/pu/*.cpp
  ${CMAKE_SOURCE_DIR}/src/au/*.cpp)
add_library(set_roles STATIC ${SET_ROLE_SOURCES})
target_link_libraries(set_roles PUBLIC set_dist)

# The command line (src/app/options.*), each layer's settings made from it, and the check a
# run can make of its own hits (--verify-every): no MPI, so the unit tests link it.
add_library(set_options STATIC
  ${CMAKE_SOURCE_DIR}/src/app/options.cpp
  ${CMAKE_SOURCE_DIR}/src/app/settings.cpp
  ${CMAKE_SOURCE_DIR}/src/app/verify_eye_rays.cpp)
target_link_libraries(set_options PUBLIC set_common)

# A rank's role map and its step (src/app/rank_roles.*, node.*): every role, over a Transport,
# so one-process tests run whole distributed renders.
add_library(set_node STATIC
  ${CMAKE_SOURCE_DIR}/src/app/node.cpp
  ${CMAKE_SOURCE_DIR}/src/app/rank_roles.cpp)
target_link_libraries(set_node PUBLIC set_roles set_options)

# The program, with the only code that calls MPI (src/comm).
file(GLOB SET_APP_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/app/*.cpp
  ${CMAKE_SOURCE_DIR}/src/comm/*.cpp)
list(REMOVE_ITEM SET_APP_SOURCES
  ${CMAKE_SOURCE_DIR}/src/app/options.cpp
  ${CMAKE_SOURCE_DIR}/src/app/settings.cpp
  ${CMAKE_SOURCE_DIR}/src/app/verify_eye_rays.cpp
  ${CMAKE_SOURCE_DIR}/src/app/node.cpp
  ${CMAKE_SOURCE_DIR}/src/app/rank_roles.cpp)
add_executable(set_mpi ${SET_APP_SOURCES})
target_link_libraries(set_mpi PRIVATE set_node MPI::MPI_CXX)
set_target_properties(set_mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# An independent double-precision tracer of the SPD ray counts, its own code with nothing from
# src/common, to check ours against (scripts/check/spd-reference, docs/spd-conventions.md).
add_executable(spd_reference ${CMAKE_SOURCE_DIR}/tools/spd_reference/spd_reference.cpp)
target_link_libraries(spd_reference PRIVATE set_flags)
set_target_properties(spd_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The peer comparison against Embree 3 (issue 6, section 5): built whenever Debian's
# libembree-dev (Embree 3) is found, so its smoke test needs no second tree; -DSET_WITH_EMBREE=OFF
# leaves it out. The rest of the build never needs Embree.
if(SET_WITH_EMBREE)
  find_package(embree 3 CONFIG QUIET)
  if(embree_FOUND)
    add_subdirectory(tools/peers)
  else()
    message(STATUS "Embree 3 not found: set_peers (tools/peers) is not built")
  endif()
endif()

if(SET_FUZZ)
  # -fno-sanitize-recover: UBSan aborts instead of printing and going on, so libFuzzer sees a
  # crash and keeps the input. Build only this target (set_mpi is not linked with sanitizers).
  add_executable(fuzz_nff ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_nff.cpp)
  target_compile_options(fuzz_nff PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=all)
  target_link_options(fuzz_nff PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_options(set_common PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=all)
  target_link_libraries(fuzz_nff PRIVATE set_common)
endif()

if(SET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
