# scadas_vision: the local scene analyser (OpenCV stays inside this target).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs objdetect)

add_library(scadas_vision STATIC
  image_decode.cpp
  local_scene_analyzer.cpp
  vision_eval.cpp
)
target_include_directories(scadas_vision PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scadas_vision
  PUBLIC scadas_core
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_objdetect scadas_warnings)
# OpenCV's headers are system headers: their warnings are not ours.
target_include_directories(scadas_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
