# scadas_model_server: the scripted Chat Completions model server. A server on
# a real loopback socket (Boost.Beast), a scripted model to answer behind it
# (it refines with the local grammar and acts like the local actuator), and
# the variants that differ from OpenAI the way llama-server and Ollama do.
# `scadas test-server` and `scadas doctor --test-server` serve it; `scadas
# eval` and the tests talk to it.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

add_library(scadas_model_server STATIC
  chat_test_server.cpp
  scripted_chat_model.cpp
  server_variants.cpp
)
target_include_directories(scadas_model_server PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(scadas_model_server
  PUBLIC scadas_core scadas_backend_openai nlohmann_json::nlohmann_json
  PRIVATE scadas_backend_local Boost::headers Threads::Threads scadas_warnings)
