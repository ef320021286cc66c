find_package(GTest REQUIRED)
include(GoogleTest)

# One suite per module; each links the library it pins.
#   scadas_test(name sources... [LABELS label...] [TIMEOUT seconds])
function(scadas_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  # The agent and both backends; the virtual vehicle is in scadas_sim.
  target_link_libraries(${name} PRIVATE scadas_core scadas_agent scadas_backend_local
                        scadas_backend_openai scadas_sim GTest::gtest GTest::gtest_main
                        scadas_warnings)
  target_compile_definitions(${name} PRIVATE
    SCADAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCADAS_BINARY="$<TARGET_FILE:scadas>")
  set(extra)
  if(T_LABELS)
    list(APPEND extra LABELS "${T_LABELS}")
  endif()
  if(T_TIMEOUT)
    list(APPEND extra TIMEOUT ${T_TIMEOUT})
  endif()
  # Tests never touch the user's own scene memory, nor read their config file
  # (~/.config/scadas/config.toml; ENVIRONMENT_MODIFICATION, as a second
  # ENVIRONMENT entry would be a list gtest_discover_tests splits).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "XDG_DATA_HOME=${CMAKE_CURRENT_BINARY_DIR}/xdg-data"
               ENVIRONMENT_MODIFICATION "XDG_CONFIG_HOME=set:${CMAKE_CURRENT_BINARY_DIR}/xdg-config"
               ${extra})
endfunction()

# The Chat Completions test server is scadas_model_server (src/model_server).

scadas_test(refiner_test refiner_test.cpp)
scadas_test(speed_policy_test speed_policy_test.cpp)
scadas_test(reply_grid_test reply_grid_test.cpp)
scadas_test(scene_belief_test scene_belief_test.cpp)
scadas_test(car_signals_test car_signals_test.cpp)
scadas_test(fleet_words_test fleet_words_test.cpp)
scadas_test(guard_test guard_test.cpp)
scadas_test(lane_change_test lane_change_test.cpp)
scadas_test(agent_test agent_test.cpp)
scadas_test(clock_test clock_test.cpp)
scadas_test(cli_test cli_test.cpp)
add_dependencies(cli_test scadas)
scadas_test(llm_client_test llm_client_test.cpp)
target_link_libraries(llm_client_test PRIVATE scadas_model_server)
scadas_test(llm_backend_test llm_backend_test.cpp)
target_link_libraries(llm_backend_test PRIVATE scadas_model_server)
scadas_test(adequacy_test adequacy_test.cpp)
target_link_libraries(adequacy_test PRIVATE scadas_model_server scadas_memory)
scadas_test(doctor_test doctor_test.cpp)
target_link_libraries(doctor_test PRIVATE scadas_model_server scadas_vision scadas_sim)
add_dependencies(doctor_test scadas)
scadas_test(streaming_test streaming_test.cpp)
target_link_libraries(streaming_test PRIVATE scadas_model_server)
scadas_test(deadline_test deadline_test.cpp)
target_link_libraries(deadline_test PRIVATE scadas_model_server scadas_memory)
scadas_test(llm_revisit_test llm_revisit_test.cpp)
target_link_libraries(llm_revisit_test PRIVATE scadas_model_server scadas_memory scadas_sim)
scadas_test(prompt_builder_test prompt_builder_test.cpp)

find_package(SQLite3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
scadas_test(memory_test memory_test.cpp)
target_link_libraries(memory_test PRIVATE scadas_memory SQLite::SQLite3 ${OpenCV_LIBS})
target_include_directories(memory_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# White-box: Recall's ranking on made-up candidate rows.
scadas_test(memory_ranking_test memory_ranking_test.cpp)
target_link_libraries(memory_ranking_test PRIVATE scadas_memory ${OpenCV_LIBS})
target_include_directories(memory_ranking_test PRIVATE ${PROJECT_SOURCE_DIR}/memory)
target_include_directories(memory_ranking_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# White-box: pins the view signature's tolerances on rendered frames.
scadas_test(memory_view_test memory_view_test.cpp)
target_link_libraries(memory_view_test PRIVATE scadas_memory scadas_sim ${OpenCV_LIBS})
target_include_directories(memory_view_test PRIVATE ${PROJECT_SOURCE_DIR}/memory)
target_include_directories(memory_view_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
scadas_test(memory_drivers_test memory_drivers_test.cpp)
target_link_libraries(memory_drivers_test PRIVATE scadas_memory SQLite::SQLite3 ${OpenCV_LIBS})
target_include_directories(memory_drivers_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
scadas_test(memory_outbox_test memory_outbox_test.cpp)
target_link_libraries(memory_outbox_test PRIVATE scadas_memory SQLite::SQLite3)
scadas_test(memory_agent_test memory_agent_test.cpp)
target_link_libraries(memory_agent_test PRIVATE scadas_memory ${OpenCV_LIBS})
target_include_directories(memory_agent_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
scadas_test(belief_agent_test belief_agent_test.cpp)
target_link_libraries(belief_agent_test PRIVATE scadas_memory scadas_sim scadas_vision)
scadas_test(memory_cli_test memory_cli_test.cpp)
add_dependencies(memory_cli_test scadas)

# Simulator suites (sim/): they link scadas_sim and OpenCV.
scadas_test(camera_renderer_test camera_renderer_test.cpp)
target_link_libraries(camera_renderer_test PRIVATE scadas_sim ${OpenCV_LIBS})
target_include_directories(camera_renderer_test PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(camera_renderer_test scadas)
scadas_test(traci_client_test traci_client_test.cpp)
target_link_libraries(traci_client_test PRIVATE scadas_sim)
# White-box: the TraCI client and codec are private to sim/.
target_include_directories(traci_client_test PRIVATE ${PROJECT_SOURCE_DIR}/sim)
# The TraCI codec on bytes alone (no sumo).
scadas_test(traci_codec_test traci_codec_test.cpp)
target_link_libraries(traci_codec_test PRIVATE scadas_sim)
target_include_directories(traci_codec_test PRIVATE ${PROJECT_SOURCE_DIR}/sim)
scadas_test(sim_bridge_test sim_bridge_test.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
target_link_libraries(sim_bridge_test PRIVATE scadas_sim PkgConfig::ZMQ)
scadas_test(demo_test demo_test.cpp)
target_link_libraries(demo_test PRIVATE scadas_demo scadas_sim scadas_memory scadas_vision)
add_dependencies(demo_test scadas)
scadas_test(sim_cli_test sim_cli_test.cpp)
target_link_libraries(sim_cli_test PRIVATE scadas_sim)
add_dependencies(sim_cli_test scadas)
# SIGINT/SIGTERM to sim, serve, demo and chat: exit 0, final output, no sumo left;
# to fleet sync: exit 1 and the rows that wait.
scadas_test(signal_stop_test signal_stop_test.cpp TIMEOUT 300)
target_link_libraries(signal_stop_test PRIVATE scadas_sim)
add_dependencies(signal_stop_test scadas)

# Vision suites (vision/): the analyser on odd inputs, rendered frames and real photos.
scadas_test(vision_test vision_test.cpp)
target_link_libraries(vision_test PRIVATE scadas_vision scadas_sim ${OpenCV_LIBS})
target_include_directories(vision_test PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(vision_test scadas)
# vision eval on a user's photos: per-image results, unscored labels, the plan after a frame.
scadas_test(vision_eval_test vision_eval_test.cpp)
target_link_libraries(vision_eval_test PRIVATE scadas_vision scadas_sim)
add_dependencies(vision_eval_test scadas)
# A recorded drive replayed (folder of frames, video file), written here with OpenCV.
scadas_test(recorded_drive_test recorded_drive_test.cpp)
target_link_libraries(recorded_drive_test PRIVATE scadas_vision scadas_sim ${OpenCV_LIBS} opencv_videoio)
target_include_directories(recorded_drive_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(recorded_drive_test scadas)
scadas_test(weather_model_test weather_model_test.cpp)
target_link_libraries(weather_model_test PRIVATE scadas_vision scadas_sim ${OpenCV_LIBS})
target_include_directories(weather_model_test PRIVATE ${OpenCV_INCLUDE_DIRS})
# The classification alone (vision/scene_classification.hpp, private): signals in, no image.
scadas_test(scene_classification_test scene_classification_test.cpp)
target_link_libraries(scene_classification_test PRIVATE scadas_vision)
target_include_directories(scene_classification_test PRIVATE ${PROJECT_SOURCE_DIR}/vision)
# scadas serve over real sockets (Beast client side in the test).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
scadas_test(server_test server_test.cpp)
target_link_libraries(server_test PRIVATE scadas_server scadas_memory Boost::headers Threads::Threads)
add_dependencies(server_test scadas)
# 50 WebSocket pages sending turns for 30 s (issue 9); `ctest -L load` runs it alone.
# The timeout bounds it even when the machine is slow (30 s of load, plus setup).
scadas_test(server_load_test server_load_test.cpp LABELS load TIMEOUT 180)
target_link_libraries(server_load_test PRIVATE scadas_server scadas_memory Boost::headers Threads::Threads
                      spdlog::spdlog)

# The voice on board (speech/): recognition, speech out, the ask-back of an
# unsure "yes", `scadas listen` and spoken replay lines; and speak_wav, which
# the browser speech test feeds to Chromium's fake microphone.
scadas_test(speech_test speech_test.cpp)
target_link_libraries(speech_test PRIVATE scadas_speech)
add_dependencies(speech_test scadas)
add_executable(speak_wav speak_wav.cpp)
target_link_libraries(speak_wav PRIVATE scadas_speech scadas_warnings)

# The browser test: headless Debian chromium driven by playwright-core (npm,
# no browser download) against `scadas serve`. npm installs into
# tests/browser/node_modules (git-ignored) in a CTest fixture.
find_program(SCADAS_NODE node)
find_program(SCADAS_NPM npm)
if(SCADAS_NODE AND SCADAS_NPM)
  add_test(NAME browser_npm_install
           COMMAND ${SCADAS_NPM} ci --no-audit --no-fund --loglevel=error
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/browser)
  set_tests_properties(browser_npm_install PROPERTIES
    FIXTURES_SETUP browser_deps
    ENVIRONMENT "PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1"
    TIMEOUT 300)
  add_test(NAME browser_serve_test
           COMMAND ${SCADAS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/serve_test.mjs
                   --scadas $<TARGET_FILE:scadas>
                   --artifacts ${PROJECT_BINARY_DIR}/artifacts)
  set_tests_properties(browser_serve_test PROPERTIES
    FIXTURES_REQUIRED browser_deps
    SKIP_RETURN_CODE 77
    TIMEOUT 240
    ENVIRONMENT "XDG_DATA_HOME=${CMAKE_CURRENT_BINARY_DIR}/xdg-data-browser"
    ENVIRONMENT_MODIFICATION "XDG_CONFIG_HOME=set:${CMAKE_CURRENT_BINARY_DIR}/xdg-config")
  add_test(NAME browser_stream_test
           COMMAND ${SCADAS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/stream_test.mjs
                   --scadas $<TARGET_FILE:scadas>
                   --artifacts ${PROJECT_BINARY_DIR}/artifacts)
  set_tests_properties(browser_stream_test PROPERTIES
    FIXTURES_REQUIRED browser_deps
    SKIP_RETURN_CODE 77
    TIMEOUT 120
    ENVIRONMENT "XDG_DATA_HOME=${CMAKE_CURRENT_BINARY_DIR}/xdg-data-browser-stream"
    ENVIRONMENT_MODIFICATION "XDG_CONFIG_HOME=set:${CMAKE_CURRENT_BINARY_DIR}/xdg-config")
  # The voice on board in a real browser: fake microphones playing espeak-ng's words.
  add_test(NAME browser_speech_test
           COMMAND ${SCADAS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/speech_test.mjs
                   --scadas $<TARGET_FILE:scadas> --speak $<TARGET_FILE:speak_wav>
                   --artifacts ${PROJECT_BINARY_DIR}/artifacts)
  set_tests_properties(browser_speech_test PROPERTIES
    FIXTURES_REQUIRED browser_deps
    SKIP_RETURN_CODE 77
    TIMEOUT 120
    ENVIRONMENT "XDG_DATA_HOME=${CMAKE_CURRENT_BINARY_DIR}/xdg-data-browser-speech"
    ENVIRONMENT_MODIFICATION "XDG_CONFIG_HOME=set:${CMAKE_CURRENT_BINARY_DIR}/xdg-config")
else()
  message(WARNING "node/npm not found: the browser tests are not registered")
endif()

# scadas eval (eval/): the quick report and the consistency regression check.
scadas_test(eval_test eval_test.cpp)
target_link_libraries(eval_test PRIVATE scadas_eval)
add_dependencies(eval_test scadas)

# Reliability and safety (issue 9): the adversarial dialogue corpus.
scadas_test(adversarial_test adversarial_test.cpp)
target_link_libraries(adversarial_test PRIVATE spdlog::spdlog)
# Fuzz targets' corpora and kept crash inputs, replayed by a plain driver.
add_subdirectory(fuzz)

# Faults at the edges: garbage from the simulator peer, a failing LLM
# endpoint, a full or read-only scene memory.
scadas_test(fault_test fault_test.cpp)
target_link_libraries(fault_test PRIVATE scadas_sim scadas_memory scadas_model_server PkgConfig::ZMQ SQLite::SQLite3)

# The refiner on the paraphrase corpus's held-out fifth (prints the figures of docs/refiner.md).
scadas_test(refiner_corpus_test refiner_corpus_test.cpp)
# The scene belief's cost per frame and the turn's p50/p99 with it (figures,
# not a test; docs/belief.md).
add_executable(belief_bench belief_bench.cpp)
target_link_libraries(belief_bench PRIVATE scadas_core scadas_agent scadas_sim scadas_vision nlohmann_json::nlohmann_json scadas_warnings)

# The module layers (docs/architecture.md): no #include or link crosses them.
add_test(NAME layers COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_layers.sh --links)
# The check itself: it must fail on a private include across modules and on a
# module exporting its private folder (planted in a copy of the tree).
add_test(NAME layers_self_test COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_layers.sh --self-test)
# docs/modules.png and docs/modules.dot show CMake's current module graph.
add_test(NAME module_graph COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/module_graph.sh --check)
# Every C++ file matches .clang-format (clang-format 14).
add_test(NAME format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
# These four read the source tree, not the binaries: scripts/sanitize.sh leaves
# them to the plain suite (ctest -LE source).
set_tests_properties(layers layers_self_test module_graph format PROPERTIES LABELS source)

# The fleet tier (issue 18) against a real PostgreSQL: ctest -L fleet.
add_subdirectory(support)
# White-box (the fleet's private headers), each starting its own server.
function(fleet_test name)
  scadas_test(${name} ${name}.cpp LABELS fleet TIMEOUT 180)
  target_link_libraries(${name} PRIVATE scadas_fleet scadas_test_postgres spdlog::spdlog)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/fleet)
endfunction()
fleet_test(fleet_server_test)
fleet_test(fleet_connection_test)
fleet_test(fleet_schema_test)
fleet_test(fleet_vehicles_test)
fleet_test(fleet_replicator_test)
fleet_test(fleet_audit_test)
fleet_test(fleet_cli_test)
add_dependencies(fleet_cli_test scadas)
# fleet init, and docs/fleet.md's recipe as written (the binary, psql, a demo car).
fleet_test(fleet_init_test)
add_dependencies(fleet_init_test scadas)
fleet_test(fleet_car_test)
# What the fleet's knowledge of a route costs the car (docs/fleet.md).
add_executable(fleet_knowledge_bench fleet_knowledge_bench.cpp)
target_link_libraries(fleet_knowledge_bench PRIVATE scadas_core scadas_memory nlohmann_json::nlohmann_json scadas_warnings)

scadas_test(real_photo_plan_test real_photo_plan_test.cpp)
target_link_libraries(real_photo_plan_test PRIVATE scadas_vision)
