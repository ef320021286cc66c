# scadas_fleet: the fleet tier on PostgreSQL (issue 18): the connection, the
# fleet schema, and the replicator that drains a car's outbox into it. The
# only module that links libpq.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

add_library(scadas_fleet STATIC
  fleet_url.cpp
  pg_connection.cpp
  fleet_schema.cpp
  fleet_schema_sql.cpp
  fleet_schema_v3_sql.cpp
  fleet_rows.cpp
  fleet_replicator.cpp
  in_memory_source.cpp
  fleet_connect.cpp
  fleet_audit.cpp
  fleet_bench.cpp
  fleet_init.cpp
)
target_include_directories(scadas_fleet PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(scadas_fleet
  PUBLIC scadas_core scadas_memory
  PRIVATE PkgConfig::LIBPQ nlohmann_json::nlohmann_json spdlog::spdlog scadas_warnings)
