# Fuzz targets (issue 9). Each target is one LLVMFuzzerTestOneInput in
# <name>.cpp. Two builds use them:
#  - every build: <name>_corpus, the entry point plus corpus_driver.cpp,
#    replays tests/fuzz/corpus/<name>/ and tests/fuzz/regressions/<name>/
#    (crash inputs kept after a fix) as a CTest test;
#  - SCADAS_FUZZ=ON with clang (scripts/fuzz.sh configures build-fuzz):
#    <name>, a libFuzzer binary with ASan + UBSan.
set(SCADAS_FUZZ_TARGETS fuzz_utterance fuzz_function_call fuzz_scene_facts fuzz_bridge_message
    fuzz_replay fuzz_traci_reply)
# What a target links besides scadas_core: the TraCI codec is private to sim/.
set(SCADAS_FUZZ_LINK_fuzz_traci_reply scadas_sim)
set(SCADAS_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

foreach(t IN LISTS SCADAS_FUZZ_TARGETS)
  if(SCADAS_FUZZ)
    add_executable(${t} ${t}.cpp)
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${t} PRIVATE scadas_core scadas_warnings ${SCADAS_FUZZ_LINK_${t}})
  endif()
  add_executable(${t}_corpus ${t}.cpp corpus_driver.cpp)
  target_link_libraries(${t}_corpus PRIVATE scadas_core scadas_warnings ${SCADAS_FUZZ_LINK_${t}})
  add_test(NAME ${t}_corpus
           COMMAND ${t}_corpus ${SCADAS_FUZZ_DIR}/corpus/${t} ${SCADAS_FUZZ_DIR}/regressions/${t})
endforeach()
