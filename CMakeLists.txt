cmake_minimum_required(VERSION 3.25)
project(scadas VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SCADAS_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(SCADAS_BUILD_TESTS "Build the GoogleTest suites" ON)
# libFuzzer targets (clang; scripts/fuzz.sh): such a build configures only the
# libraries the targets need.
option(SCADAS_FUZZ "Build only the libFuzzer targets and their libraries (clang)" OFF)

# Warnings for every project target, through one interface library.
add_library(scadas_warnings INTERFACE)
target_compile_options(scadas_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       $<$<BOOL:${SCADAS_WERROR}>:-Werror>)

find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)

# The layers (docs/architecture.md): core, then memory / vision / sim and the
# two backends, then the agent, then the applications. scripts/check_layers.sh
# fails CI when an #include crosses them.
add_subdirectory(src/core)              # scadas_core: shared types and interfaces
add_subdirectory(src/backends/local)    # scadas_backend_local: grammar, policy, templates
add_subdirectory(src/backends/openai)   # scadas_backend_openai: Chat Completions (libcurl)
if(SCADAS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SCADAS_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  enable_testing()
  add_subdirectory(tests/fuzz)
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
add_subdirectory(eval)         # scadas_eval: `scadas eval`, and the fake model server
add_subdirectory(src/cli)      # the scadas executable, at build/scadas

if(SCADAS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
