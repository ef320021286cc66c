# scadas_vision: the local scene analyser and the recorded-drive reader
# (OpenCV stays inside this target; videoio reads the videos).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs objdetect videoio)

# The weather model is data (data/vision/weather_model.json, written by
# `scadas vision train`) compiled into the library: the binary needs no file.
set(SCADAS_WEATHER_MODEL_FILE ${PROJECT_SOURCE_DIR}/data/vision/weather_model.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SCADAS_WEATHER_MODEL_FILE})
file(READ ${SCADAS_WEATHER_MODEL_FILE} SCADAS_WEATHER_MODEL_JSON)
configure_file(weather_model_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/weather_model_data.cpp @ONLY)

# The analyser: frame_signals (pixels -> numbers, with the haze, lane and
# road-user helpers) then scene_classification (numbers -> SceneAnalysis).
add_library(scadas_vision STATIC
  drive_recording.cpp
  frame_signals.cpp
  haze_fit.cpp
  image_decode.cpp
  image_stats.cpp
  labelled_frames.cpp
  lane_markings.cpp
  local_scene_analyzer.cpp
  road_users.cpp
  scene_classification.cpp
  vision_eval.cpp
  weather_model.cpp
  weather_train.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/weather_model_data.cpp
)
target_include_directories(scadas_vision PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scadas_vision
  PUBLIC scadas_core
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_objdetect opencv_videoio scadas_warnings)
# OpenCV's headers are system headers: their warnings are not ours.
target_include_directories(scadas_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
