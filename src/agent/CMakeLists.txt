# scadas_agent: the turn. Refiner -> context (telemetry, the scene belief over
# the camera's frames, scene memory) -> actuator -> responder, with the
# confirmation gate and the function-call guard before the vehicle; and the
# scripted session (a replay file's turns over a virtual vehicle).
add_library(scadas_agent STATIC
  agent.cpp
  agent_actuate.cpp
  agent_memory.cpp
  agent_scene.cpp
  turn_notes.cpp
  confirmation_gate.cpp
  scene_belief.cpp
  belief_words.cpp
  fleet_words.cpp
  frame_plan.cpp
  recorded_drive.cpp
  session_runner.cpp
)
target_link_libraries(scadas_agent
  PUBLIC scadas_core scadas_memory scadas_backend_local
  PRIVATE scadas_backend_openai scadas_sim scadas_vision spdlog::spdlog scadas_warnings)
