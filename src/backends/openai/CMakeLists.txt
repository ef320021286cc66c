# scadas_backend_openai: the modules as prompts to any OpenAI-compatible Chat
# Completions server (the only library that links libcurl). A refused or failed
# model answer falls back to modules the caller gives it (the local backend).

find_package(CURL REQUIRED)

add_library(scadas_backend_openai STATIC
  prompt_library.cpp
  prompt_builder.cpp
  adequacy_guard.cpp
  http_llm_client.cpp
  http_transport.cpp
  server_probe.cpp
  server_context.cpp
  streaming.cpp
  recording_llm_client.cpp
  llm_session.cpp
  llm_refiner.cpp
  llm_responder.cpp
  llm_actuator.cpp
  llm_scene_analyzer.cpp
  llm_fallback.cpp
  model_watch.cpp
  llm_modules.cpp
)
target_include_directories(scadas_backend_openai PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scadas_backend_openai
  PUBLIC scadas_core
  PRIVATE spdlog::spdlog CURL::libcurl scadas_warnings)
