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

# The Chat Completions test server (Boost.Beast on loopback).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
add_library(scadas_test_support STATIC support/chat_test_server.cpp)
target_include_directories(scadas_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scadas_test_support PUBLIC Boost::headers Threads::Threads nlohmann_json::nlohmann_json
                      PRIVATE scadas_warnings)

scadas_test(refiner_test refiner_test.cpp)
scadas_test(speed_policy_test speed_policy_test.cpp)
scadas_test(guard_test guard_test.cpp)
scadas_test(agent_test agent_test.cpp)
scadas_test(cli_test cli_test.cpp)
add_dependencies(cli_test scadas)
scadas_test(llm_client_test llm_client_test.cpp)
target_link_libraries(llm_client_test PRIVATE scadas_test_support)
scadas_test(llm_backend_test llm_backend_test.cpp)
target_link_libraries(llm_backend_test PRIVATE scadas_test_support)
scadas_test(prompt_builder_test prompt_builder_test.cpp)
