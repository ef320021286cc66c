# scadas_core: the pipeline, the local backend and the contracts' JSON forms.

# The tool schemas are embedded so the binary needs no prompts/ at run time.
set(SCADAS_TOOLS_FILE ${PROJECT_SOURCE_DIR}/prompts/tools.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SCADAS_TOOLS_FILE})
file(READ ${SCADAS_TOOLS_FILE} SCADAS_TOOLS_JSON)
configure_file(embedded_tools.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_tools.cpp @ONLY)

add_library(scadas_core STATIC
  status.cpp
  scene.cpp
  units.cpp
  metadata.cpp
  adas_function.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_tools.cpp
  speed_policy.cpp
  confirmation_gate.cpp
  virtual_vehicle.cpp
  turn_trace.cpp
  replay.cpp
  agent.cpp
  local/utterance_normalizer.cpp
  local/local_refiner.cpp
  local/local_responder.cpp
  local/local_actuator.cpp
)
target_include_directories(scadas_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(scadas_core
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog scadas_warnings)
