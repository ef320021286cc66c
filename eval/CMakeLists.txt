# The evaluation (`scadas eval`) and the fake model server it shares with the tests.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

# Test doubles for the one network edge we cannot reach, the LLM provider: a
# Chat Completions server on a real loopback socket (Boost.Beast) and a
# scripted model to answer behind it. Used by the tests and by `scadas eval`.
add_library(scadas_test_support STATIC
  support/chat_test_server.cpp
  support/scripted_chat_model.cpp
  support/server_variants.cpp
)
target_include_directories(scadas_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scadas_test_support
  PUBLIC scadas_core scadas_backend_openai Boost::headers Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE scadas_backend_local scadas_warnings)

add_library(scadas_eval STATIC
  eval.cpp
  eval_context.cpp
  fake_model.cpp
  section_speed.cpp
  section_revisits.cpp
  section_laps.cpp
  section_latency.cpp
  section_model_latency.cpp
  section_tokens.cpp
  section_vision.cpp
  section_adequacy.cpp
  section_streaming.cpp
  section_speech.cpp
  consistency.cpp
  recording.cpp
  session_runner.cpp
  plot.cpp
)
target_include_directories(scadas_eval PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scadas_eval
  PUBLIC scadas_core scadas_backend_openai
  PRIVATE scadas_agent scadas_backend_local scadas_vision scadas_speech scadas_sim scadas_memory
          scadas_test_support scadas_warnings)
# Where data/sessions is found by default.
target_compile_definitions(scadas_eval PRIVATE SCADAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
