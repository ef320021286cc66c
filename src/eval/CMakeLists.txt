# scadas_eval: `scadas eval`. It runs the sessions against the local modules
# and against the scripted model server (scadas_model_server).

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
  section_deadline.cpp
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
          scadas_model_server scadas_warnings)
# Where data/sessions is found by default.
target_compile_definitions(scadas_eval PRIVATE SCADAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
