# Fuzz targets (issue 9). Each target is one LLVMFuzzerTestOneInput in
# <name>.cpp. Two builds use them:
#  - every build: <name>_corpus, the entry point plus corpus_driver.cpp,
#    replays tests/fuzz/corpus/<name>/ and tests/fuzz/regressions/<name>/
#    (crash inputs kept after a fix) as a CTest test;
#  - SCADAS_FUZZ=ON with clang (scripts/fuzz.sh configures build-fuzz):
#    <name>, a libFuzzer binary with ASan + UBSan.
set(SCADAS_FUZZ_TARGETS fuzz_utterance fuzz_function_call fuzz_scene_facts fuzz_bridge_message
    fuzz_replay fuzz_traci_reply fuzz_wav)
# The TraCI codec is private to sim/ and needs only scadas_core and SUMO's
# constants header, so its target compiles it in: the libFuzzer build has no
# scadas_sim, and this way the codec is instrumented there.
set(SCADAS_FUZZ_SOURCES_fuzz_traci_reply ${PROJECT_SOURCE_DIR}/sim/traci_codec.cpp)
set(SCADAS_FUZZ_INCLUDES_fuzz_traci_reply ${PROJECT_SOURCE_DIR}/sim)
set(SCADAS_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})
# What the targets parse lives in the core and the two backends.
set(SCADAS_FUZZ_LIBS scadas_core scadas_backend_local scadas_backend_openai)

foreach(t IN LISTS SCADAS_FUZZ_TARGETS)
  if(SCADAS_FUZZ)
    add_executable(${t} ${t}.cpp ${SCADAS_FUZZ_SOURCES_${t}})
    target_include_directories(${t} PRIVATE ${SCADAS_FUZZ_INCLUDES_${t}})
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${t} PRIVATE ${SCADAS_FUZZ_LIBS} scadas_warnings)
  endif()
  add_executable(${t}_corpus ${t}.cpp corpus_driver.cpp ${SCADAS_FUZZ_SOURCES_${t}})
  target_include_directories(${t}_corpus PRIVATE ${SCADAS_FUZZ_INCLUDES_${t}})
  target_link_libraries(${t}_corpus PRIVATE ${SCADAS_FUZZ_LIBS} scadas_warnings)
  add_test(NAME ${t}_corpus
           COMMAND ${t}_corpus ${SCADAS_FUZZ_DIR}/corpus/${t} ${SCADAS_FUZZ_DIR}/regressions/${t})
endforeach()
