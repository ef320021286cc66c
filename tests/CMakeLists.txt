find_package(GTest REQUIRED)
include(GoogleTest)

# One suite per module; each links the library it pins.
function(scadas_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE scadas_core GTest::gtest GTest::gtest_main scadas_warnings)
  target_compile_definitions(${name} PRIVATE
    SCADAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCADAS_BINARY="$<TARGET_FILE:scadas>")
  # Tests never touch the user's own scene memory.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "XDG_DATA_HOME=${CMAKE_CURRENT_BINARY_DIR}/xdg-data")
endfunction()

scadas_test(refiner_test refiner_test.cpp)
scadas_test(speed_policy_test speed_policy_test.cpp)
scadas_test(guard_test guard_test.cpp)
scadas_test(agent_test agent_test.cpp)
scadas_test(cli_test cli_test.cpp)
add_dependencies(cli_test scadas)

find_package(SQLite3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
scadas_test(memory_test memory_test.cpp)
target_link_libraries(memory_test PRIVATE scadas_memory SQLite::SQLite3 ${OpenCV_LIBS})
target_include_directories(memory_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
scadas_test(memory_agent_test memory_agent_test.cpp)
target_link_libraries(memory_agent_test PRIVATE scadas_memory ${OpenCV_LIBS})
target_include_directories(memory_agent_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
scadas_test(memory_cli_test memory_cli_test.cpp)
add_dependencies(memory_cli_test scadas)
