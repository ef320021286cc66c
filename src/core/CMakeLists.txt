# scadas_core: the shared types and the small interfaces every module speaks
# (Status/Result, Scene, FunctionCall, Metadata, MemoryHit, PendingProposal,
# the speed recommendation, TurnTrace, the Clock seam; Refiner, Responder, Actuator,
# SceneAnalyzer, Vehicle). It links nothing but nlohmann-json.

# prompts/ (the tool schemas the guard validates calls against, and the
# openai backend's templates) is embedded so the binary needs no prompts/ at
# run time; a prompts directory given at run time overrides the templates.
file(GLOB SCADAS_PROMPT_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/prompts/*)
set(SCADAS_EMBEDDED_PROMPTS ${CMAKE_CURRENT_BINARY_DIR}/embedded_prompts.cpp)
add_custom_command(
  OUTPUT ${SCADAS_EMBEDDED_PROMPTS}
  COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/prompts -DOUT=${SCADAS_EMBEDDED_PROMPTS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_prompts.cmake
  DEPENDS ${SCADAS_PROMPT_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_prompts.cmake
  COMMENT "Embedding prompts/")

add_library(scadas_core STATIC
  ${SCADAS_EMBEDDED_PROMPTS}
  status.cpp
  scene.cpp
  road_conditions.cpp
  units.cpp
  metadata.cpp
  function_call.cpp
  adas_functions.cpp
  speed_policy.cpp
  turn_trace.cpp
  bridge_messages.cpp
  utterance_normalizer.cpp
  sentences.cpp
  file_bytes.cpp
  image_header.cpp
  audio.cpp
  process_tuning.cpp
  replay.cpp
  clock.cpp
  model_health.cpp
)
target_include_directories(scadas_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(scadas_core PUBLIC nlohmann_json::nlohmann_json PRIVATE scadas_warnings)
