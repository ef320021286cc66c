find_package(GTest REQUIRED)
include(GoogleTest)

# One suite per module; each links the library it pins.
function(scadas_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE scadas_core GTest::gtest GTest::gtest_main scadas_warnings)
  target_compile_definitions(${name} PRIVATE
    SCADAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCADAS_BINARY="$<TARGET_FILE:scadas>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

scadas_test(refiner_test refiner_test.cpp)
scadas_test(speed_policy_test speed_policy_test.cpp)
scadas_test(guard_test guard_test.cpp)
scadas_test(agent_test agent_test.cpp)
scadas_test(cli_test cli_test.cpp)
add_dependencies(cli_test scadas)

# Simulator suites (sim/): they link scadas_sim and OpenCV.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
scadas_test(camera_renderer_test camera_renderer_test.cpp)
target_link_libraries(camera_renderer_test PRIVATE scadas_sim ${OpenCV_LIBS})
target_include_directories(camera_renderer_test PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(camera_renderer_test scadas)

# Vision suites (vision/): the analyser on odd inputs, rendered frames and real photos.
scadas_test(vision_test vision_test.cpp)
target_link_libraries(vision_test PRIVATE scadas_vision scadas_sim ${OpenCV_LIBS})
target_include_directories(vision_test PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(vision_test scadas)
