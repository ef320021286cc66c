// The server probe behind `scadas doctor --backend openai`: one request of
// each kind the agent sends, against the configured Chat Completions server,
// and what the agent does about each thing the server cannot do.
//
// Real servers differ: llama.cpp's llama-server and Ollama speak the
// protocol, but a build or a model may refuse `tools`, ignore
// `response_format`, take no images, not stream, or send no `usage`.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "scadas/backends/openai/llm_client.hpp"

namespace scadas {

struct ProbeCheck {
  std::string name;  // "reachable", "models", "chat", "usage", "tools", "json_schema", "images",
                     // "streaming"
  bool ok = false;
  std::string seen;        // what the server did, in a few words
  std::string agent_does;  // what the agent does with this server about it
};

struct ProbeReport {
  std::string url;                  // the Chat Completions URL probed
  std::vector<std::string> models;  // as /models lists them
  double round_trip_ms = 0;         // the plain chat request, connection included
  std::vector<ProbeCheck> checks;
  bool usable() const;  // reachable and answers a plain chat request
};

// Sends one request per check (about 7), each with the config's timeout.
ProbeReport ProbeServer(const LlmConfig& config);

void to_json(nlohmann::json& j, const ProbeReport& r);

// The table `scadas doctor` prints.
std::string FormatProbeReport(const ProbeReport& r);

}  // namespace scadas
