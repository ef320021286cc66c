cmake_minimum_required(VERSION 3.25)
# The default build: optimised, with line tables (-g1: file, line and function
# in a backtrace or a sanitizer report) rather than full debug info, which is
# about a quarter of the compile time (docs/build.md). For a debugger's
# variables: -DCMAKE_BUILD_TYPE=Debug, or -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g".
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "Flags of the default build")
project(scadas VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# ccache when it is installed (a rebuild after a branch switch or a fresh
# worktree then compiles only what changed); CI machines have none.
find_program(SCADAS_CCACHE ccache)
if(SCADAS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${SCADAS_CCACHE}")
endif()

# GNU gold links the tests' executables in about a third of the default
# linker's time (binutils has it; the toolchain's default is used without).
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=gold SCADAS_HAVE_GOLD)
if(SCADAS_HAVE_GOLD)
  add_link_options(-fuse-ld=gold)
endif()

option(SCADAS_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
# Precompiled headers for the heavy third-party headers (docs/build.md). OFF
# builds every file from its own includes alone (a check that each file
# includes what it uses).
option(SCADAS_PCH "Precompile nlohmann/json, Boost.Beast, OpenCV, faiss, spdlog, CLI11, gtest" ON)
# Unity builds: each library compiles its files in batches, one translation
# unit a batch, so the headers every file includes (core's, the standard
# library's, the PCH's) are read once a batch instead of once a file.
# docs/build.md has the figures. OFF compiles every file on its own (what an
# editor's one-file rebuild does; CI's format and layer checks do not need it).
option(SCADAS_UNITY "Compile each library's files in batches (unity build)" ON)
if(SCADAS_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
option(SCADAS_BUILD_TESTS "Build the GoogleTest suites" ON)
# libFuzzer targets (clang; scripts/fuzz.sh): such a build configures only the
# libraries the targets need.
option(SCADAS_FUZZ "Build only the libFuzzer targets and their libraries (clang)" OFF)

# scadas_precompile(target header...): the target's translation units start
# from one precompiled header of these (each target its own: the targets'
# flags differ). A library of a few files gains nothing and gets none.
function(scadas_precompile target)
  if(SCADAS_PCH AND TARGET ${target})
    target_precompile_headers(${target} PRIVATE ${ARGN})
    # Clang stamps a precompiled header with its inputs' times and refuses it
    # when they differ: a header ccache brings back from another build folder.
    if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      target_compile_options(${target} PRIVATE "SHELL:-Xclang -fno-pch-timestamp")
    endif()
    scadas_pch_warnings(${target})
  endif()
endfunction()
# GCC 12 warns -Warray-bounds inside libstdc++'s std::string operator+ (its
# known false positive) once <string> comes from a precompiled header, where
# the system-header exemption no longer hides it (fleet/pg_connection.cpp and
# two tests). A warning still, never an error under SCADAS_WERROR.
function(scadas_pch_warnings target)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-error=array-bounds)
  endif()
endfunction()
set(SCADAS_PCH_STD <string> <vector> <map> <memory> <optional> <functional> <sstream>)

# Warnings for every project target, through one interface library.
add_library(scadas_warnings INTERFACE)
target_compile_options(scadas_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       $<$<BOOL:${SCADAS_WERROR}>:-Werror>)

find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)

# The layers (docs/architecture.md): core; then memory, vision, sim and the two
# backends; then the agent, fleet and the model server; then the applications.
# scripts/check_layers.sh fails CI when an #include or a link crosses them.
add_subdirectory(src/core)              # scadas_core: shared types and interfaces
add_subdirectory(src/backends/local)    # scadas_backend_local: grammar, policy, templates
add_subdirectory(src/backends/openai)   # scadas_backend_openai: Chat Completions (libcurl)
if(SCADAS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SCADAS_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  enable_testing()
  add_subdirectory(tests/fuzz)
  scadas_precompile(scadas_core <nlohmann/json.hpp> ${SCADAS_PCH_STD})
  scadas_precompile(scadas_backend_local <nlohmann/json.hpp> ${SCADAS_PCH_STD})
  scadas_precompile(scadas_backend_openai <nlohmann/json.hpp> <spdlog/spdlog.h> ${SCADAS_PCH_STD})
  return()
endif()
add_subdirectory(memory)       # scadas_memory: SQLite + faiss scene memory
add_subdirectory(fleet)        # scadas_fleet: the fleet tier on PostgreSQL (libpq)
add_subdirectory(vision)       # scadas_vision: the local scene analyser (OpenCV)
add_subdirectory(sim)          # scadas_sim: SUMO bridge, camera, virtual vehicle
add_subdirectory(speech)       # scadas_speech: PocketSphinx recognition, espeak-ng speech out
add_subdirectory(src/agent)    # scadas_agent: the turn, the gate, the scene belief
add_subdirectory(src/demo)     # scadas_demo: `scadas demo`
add_subdirectory(src/server)   # scadas_server: HTTP + WebSocket, the page (web/)
add_subdirectory(src/model_server)  # scadas_model_server: the scripted Chat Completions server
add_subdirectory(src/eval)     # scadas_eval: `scadas eval`
add_subdirectory(src/cli)      # the scadas executable, at build/scadas

if(SCADAS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Which heavy headers each target's files include (directly or through a
# public header: nearly every file gets nlohmann/json from core's headers).
scadas_precompile(scadas_core <nlohmann/json.hpp> ${SCADAS_PCH_STD})
scadas_precompile(scadas_backend_local <nlohmann/json.hpp> ${SCADAS_PCH_STD})
scadas_precompile(scadas_backend_openai <nlohmann/json.hpp> <spdlog/spdlog.h> ${SCADAS_PCH_STD})
scadas_precompile(scadas_memory <nlohmann/json.hpp> <opencv2/core.hpp> <opencv2/imgproc.hpp>
                  <opencv2/imgcodecs.hpp> <faiss/IndexHNSW.h> <faiss/IndexIDMap.h> ${SCADAS_PCH_STD})
scadas_precompile(scadas_fleet <nlohmann/json.hpp> <spdlog/spdlog.h> ${SCADAS_PCH_STD})
scadas_precompile(scadas_vision <nlohmann/json.hpp> <opencv2/core.hpp> <opencv2/imgproc.hpp>
                  <opencv2/imgcodecs.hpp> ${SCADAS_PCH_STD})
scadas_precompile(scadas_sim <nlohmann/json.hpp> <opencv2/core.hpp> <opencv2/imgproc.hpp>
                  ${SCADAS_PCH_STD})
scadas_precompile(scadas_agent <nlohmann/json.hpp> <spdlog/spdlog.h> ${SCADAS_PCH_STD})
scadas_precompile(scadas_server <nlohmann/json.hpp> <spdlog/spdlog.h> <boost/asio.hpp>
                  <boost/beast.hpp> <boost/beast/websocket.hpp> ${SCADAS_PCH_STD})
scadas_precompile(scadas_model_server <nlohmann/json.hpp> ${SCADAS_PCH_STD})
scadas_precompile(scadas_eval <nlohmann/json.hpp> ${SCADAS_PCH_STD})
scadas_precompile(scadas <nlohmann/json.hpp> <CLI/CLI.hpp> <spdlog/spdlog.h> ${SCADAS_PCH_STD})
# The test suites are one file each: they share one header, precompiled once
# (GCC; the flags of every suite are the same, scadas_test() sets them).
if(SCADAS_PCH AND SCADAS_BUILD_TESTS AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  get_property(scadas_test_targets DIRECTORY tests PROPERTY BUILDSYSTEM_TARGETS)
  set(scadas_pch_from "")
  foreach(t IN LISTS scadas_test_targets)
    get_target_property(libs ${t} LINK_LIBRARIES)
    if(NOT "GTest::gtest_main" IN_LIST libs)
      continue()
    endif()
    scadas_pch_warnings(${t})
    if(NOT scadas_pch_from)
      set(scadas_pch_from ${t})
      target_precompile_headers(${t} PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> ${SCADAS_PCH_STD})
    else()
      target_precompile_headers(${t} REUSE_FROM ${scadas_pch_from})
    endif()
  endforeach()
endif()
