# scadas_memory: the scene memory (SQLite store, faiss index, OpenCV embedding).
find_package(SQLite3 REQUIRED)
find_package(OpenMP REQUIRED)  # faiss's exported target needs OpenMP::OpenMP_CXX
find_package(faiss REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(scadas_memory STATIC
  embedding.cpp
  frame_decode.cpp
  frame_features.cpp
  view_signature.cpp
  sqlite_db.cpp
  vector_index.cpp
  schema.cpp
  index_sync.cpp
  ranking.cpp
  scene_memory_open.cpp
  scene_store.cpp
  scene_recall.cpp
  outbox_sql.cpp
  memory_outbox.cpp
  memory_bench.cpp
  audit_query.cpp
  audit_entry_json.cpp
)
target_include_directories(scadas_memory PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_include_directories(scadas_memory SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(scadas_memory
  PUBLIC scadas_core
  PRIVATE SQLite::SQLite3 faiss OpenMP::OpenMP_CXX ${OpenCV_LIBS} nlohmann_json::nlohmann_json scadas_warnings)
