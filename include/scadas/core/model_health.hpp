// ModelHealth: how the model behind a backend is doing, turn by turn, as the
// agent, the TurnTrace and `scadas doctor` see it.
//
// A turn has a deadline from the moment the driver finished speaking: a
// module whose model has not answered by then is answered on board. A model
// that fails or is too slow on `set_aside_after` turns in a row is set aside
// (every module answers on board without asking it); it is probed in the
// background and taken back when it answers well again.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

namespace scadas {

enum class ModelStanding { kInUse, kSetAside };

struct ModelHealthReport {
  ModelStanding standing = ModelStanding::kInUse;
  int bad_turns_in_a_row = 0;
  std::string last_trouble;           // why the newest bad turn was bad ("" if none)
  bool set_aside_this_turn = false;   // this turn set it aside (the driver is told once)
  bool taken_back_this_turn = false;  // a probe took it back since the last turn
  int probes = 0;                     // background probes since it was set aside
  double deadline_s = 0;              // the turn deadline (0: none)
  int context_tokens = 0;             // the server's context size (0: not known)
  std::string context_source;         // "/props", "/api/show", "error", "setting", ""
};

void to_json(nlohmann::json& j, const ModelHealthReport& r);

class ModelHealth {
 public:
  virtual ~ModelHealth() = default;
  // The driver finished speaking: the turn's deadline runs from now.
  virtual void BeginTurn() = 0;
  // The turn's modules are done: its calls decide whether it was a bad turn.
  virtual void EndTurn() = 0;
  virtual ModelHealthReport Report() const = 0;
};

}  // namespace scadas
