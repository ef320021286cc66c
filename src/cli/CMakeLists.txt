add_executable(scadas
  main.cpp
  config_file.cpp
  session_printer.cpp
  cmd_replay.cpp
  cmd_chat.cpp
  cmd_memory.cpp
  cmd_fleet.cpp
  fleet_replication.cpp
  cmd_vision.cpp
  cmd_listen.cpp
  cmd_vision_train.cpp
  cmd_sim.cpp
  cmd_demo.cpp
  cmd_serve.cpp
  cmd_eval.cpp
  stop_signals.cpp
  cmd_doctor.cpp
  cmd_test_server.cpp
)
target_link_libraries(scadas PRIVATE
  scadas_core scadas_memory scadas_fleet scadas_vision scadas_speech scadas_sim scadas_backend_local scadas_backend_openai
  scadas_agent scadas_demo scadas_server scadas_eval scadas_model_server
  CLI11::CLI11 spdlog::spdlog scadas_warnings)
# The README's commands call build/scadas.
set_target_properties(scadas PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(scadas PRIVATE SCADAS_SOURCE_DIR_FOR_CLI="${PROJECT_SOURCE_DIR}")
