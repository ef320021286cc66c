# scadas_core: the pipeline, the local backend and the contracts' JSON forms.

# Prompt templates and tool schemas are embedded so the binary needs no
# prompts/ at run time; a prompts directory given at run time overrides them.
file(GLOB SCADAS_PROMPT_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/prompts/*)
set(SCADAS_EMBEDDED_PROMPTS ${CMAKE_CURRENT_BINARY_DIR}/embedded_prompts.cpp)
add_custom_command(
  OUTPUT ${SCADAS_EMBEDDED_PROMPTS}
  COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/prompts -DOUT=${SCADAS_EMBEDDED_PROMPTS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_prompts.cmake
  DEPENDS ${SCADAS_PROMPT_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_prompts.cmake
  COMMENT "Embedding prompts/")

# The refiner's paraphrase corpus, embedded for the intent classifier.
set(SCADAS_CORPUS_FILE ${PROJECT_SOURCE_DIR}/data/refiner/paraphrases.tsv)
set(SCADAS_EMBEDDED_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/embedded_paraphrases.cpp)
add_custom_command(
  OUTPUT ${SCADAS_EMBEDDED_CORPUS}
  COMMAND ${CMAKE_COMMAND} -DIN=${SCADAS_CORPUS_FILE} -DOUT=${SCADAS_EMBEDDED_CORPUS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_corpus.cmake
  DEPENDS ${SCADAS_CORPUS_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/embed_corpus.cmake
  COMMENT "Embedding data/refiner/paraphrases.tsv")

find_package(CURL REQUIRED)

add_library(scadas_core STATIC
  status.cpp
  scene.cpp
  units.cpp
  metadata.cpp
  adas_function.cpp
  ${SCADAS_EMBEDDED_PROMPTS}
  prompt_library.cpp
  llm/adequacy_guard.cpp
  llm/http_llm_client.cpp
  llm/http_transport.cpp
  llm/server_probe.cpp
  llm/streaming.cpp
  llm/prompt_builder.cpp
  llm/recording_llm_client.cpp
  llm/llm_modules.cpp
  speed_policy.cpp
  confirmation_gate.cpp
  virtual_vehicle.cpp
  turn_trace.cpp
  replay.cpp
  bridge_messages.cpp
  agent.cpp
  local/utterance_normalizer.cpp
  local/local_refiner.cpp
  ${SCADAS_EMBEDDED_CORPUS}
  refiner/paraphrase_corpus.cpp
  refiner/intent_classifier.cpp
  local/local_responder.cpp
  local/local_actuator.cpp
)
target_include_directories(scadas_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(scadas_core
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog CURL::libcurl scadas_warnings)

# scadas_belief: the scene belief over time (src/belief/). It needs only the
# core's value types and speed policy, and the agent in the core uses it:
# CMake links the two static libraries as a cycle.
add_library(scadas_belief STATIC belief/scene_belief.cpp belief/belief_words.cpp)
target_include_directories(scadas_belief PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(scadas_belief PUBLIC scadas_core nlohmann_json::nlohmann_json
                      PRIVATE scadas_warnings)
target_link_libraries(scadas_core PUBLIC scadas_belief)
