# scadas_demo: `scadas demo`, the paper's drive: SUMO, the bridge, the agent
# and a scripted driver on repeated laps.
add_library(scadas_demo STATIC demo.cpp)
target_link_libraries(scadas_demo
  PUBLIC scadas_core scadas_sim
  PRIVATE scadas_agent scadas_warnings)
