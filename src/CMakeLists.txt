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
  local/local_responder.cpp
  local/local_actuator.cpp
)
target_include_directories(scadas_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(scadas_core
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog CURL::libcurl scadas_warnings)
