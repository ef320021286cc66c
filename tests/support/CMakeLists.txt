# scadas_test_postgres: a throwaway PostgreSQL server for the fleet tests and a
# TCP proxy that can cut the link to it.
add_library(scadas_test_postgres STATIC postgres_server.cpp tcp_proxy.cpp)
target_include_directories(scadas_test_postgres PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scadas_test_postgres PUBLIC scadas_core PRIVATE scadas_warnings)
