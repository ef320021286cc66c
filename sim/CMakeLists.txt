# scadas_sim: the SUMO bridge (TraCI client, ZeroMQ bridge, SUMO vehicle) and
# the front-camera renderer.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(scadas_sim STATIC
  camera_renderer.cpp
)
target_include_directories(scadas_sim PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(scadas_sim
  PUBLIC scadas_core
  PRIVATE ${OpenCV_LIBS} scadas_warnings)
