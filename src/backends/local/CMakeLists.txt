# scadas_backend_local: the deterministic backend (grammar refiner, intent
# classifier over the paraphrase corpus, policy-grounded responder, actuator).

# The refiner's paraphrase corpus, embedded for the intent classifier.
set(SCADAS_CORPUS_FILE ${PROJECT_SOURCE_DIR}/data/refiner/paraphrases.tsv)
set(SCADAS_EMBEDDED_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/embedded_paraphrases.cpp)
add_custom_command(
  OUTPUT ${SCADAS_EMBEDDED_CORPUS}
  COMMAND ${CMAKE_COMMAND} -DIN=${SCADAS_CORPUS_FILE} -DOUT=${SCADAS_EMBEDDED_CORPUS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_corpus.cmake
  DEPENDS ${SCADAS_CORPUS_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/embed_corpus.cmake
  COMMENT "Embedding data/refiner/paraphrases.tsv")

add_library(scadas_backend_local STATIC
  local_refiner.cpp
  refiner_text.cpp
  refiner_grammar.cpp
  refiner_decision_rules.cpp
  refiner_lane_keeping_rule.cpp
  refiner_function_rule.cpp
  refiner_gap_rule.cpp
  refiner_speed_rules.cpp
  refiner_query_rules.cpp
  refiner_clarification.cpp
  local_responder.cpp
  local_actuator.cpp
  local_modules.cpp
  paraphrase_corpus.cpp
  intent_classifier.cpp
  ${SCADAS_EMBEDDED_CORPUS}
)
target_link_libraries(scadas_backend_local PUBLIC scadas_core PRIVATE scadas_warnings)
