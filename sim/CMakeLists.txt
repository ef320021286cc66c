# scadas_sim: the vehicles. The SUMO bridge (TraCI client, ZeroMQ bridge, SUMO
# vehicle), the front-camera renderer, and the virtual vehicle (no simulator).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
find_package(Threads REQUIRED)

add_library(scadas_sim STATIC
  camera_renderer.cpp
  camera_geometry.cpp
  camera_scene.cpp
  camera_weather.cpp
  camera_output.cpp
  synthetic_scenario.cpp
  traci_codec.cpp
  traci_client.cpp
  sim_bridge.cpp
  sumo_vehicle.cpp
  virtual_vehicle.cpp
  simulated_driver.cpp
)
target_include_directories(scadas_sim PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(scadas_sim PUBLIC SCADAS_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")
target_link_libraries(scadas_sim
  PUBLIC scadas_core
  PRIVATE ${OpenCV_LIBS} PkgConfig::ZMQ Threads::Threads scadas_warnings)
