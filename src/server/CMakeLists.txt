# scadas_server: `scadas serve` (Boost.Beast HTTP + WebSocket, header-only)
# and its load generator (`scadas serve bench`),
# with the page from web/ embedded at build time.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

file(GLOB SCADAS_WEB_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/web/*)
set(SCADAS_EMBEDDED_WEB ${CMAKE_CURRENT_BINARY_DIR}/embedded_web.cpp)
add_custom_command(
  OUTPUT ${SCADAS_EMBEDDED_WEB}
  COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/web -DOUT=${SCADAS_EMBEDDED_WEB}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${SCADAS_WEB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding web/")

add_library(scadas_server STATIC
  server.cpp
  hub.cpp
  sessions.cpp
  operations.cpp
  http_wire.cpp
  engine.cpp
  load.cpp
  ${SCADAS_EMBEDDED_WEB}
)
target_include_directories(scadas_server PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scadas_server
  PUBLIC scadas_core scadas_agent scadas_speech
  PRIVATE scadas_memory Boost::headers Threads::Threads spdlog::spdlog scadas_warnings)
