#include "session_printer.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

namespace scadas::cli {

void PrintTurn(const TurnTrace& t, bool json, std::ostream& out) {
  if (json) {
    out << nlohmann::json(t).dump() << "\n";
    out.flush();
    return;
  }
  out << "you>    " << t.utterance;
  if (t.heard_confidence) {  // spoken: what the recogniser heard, and how surely
    char sure[48];
    std::snprintf(sure, sizeof sure, "   (heard, confidence %.2f)", *t.heard_confidence);
    out << sure;
  }
  out << "\n";
  out << "scadas> " << t.response << "\n";
  PrintTurnDetails(t, out);
}

void PrintTurnDetails(const TurnTrace& t, std::ostream& out) {
  // Reusing stored facts instead of looking is worth seeing: it is what a
  // driver would question if the weather had changed.
  if (t.scene_read && t.scene_source == "memory")
    out << "        [scene from memory: this view was seen here before, vision skipped]\n";
  if (t.proposal) {
    out << "        [pending: " << t.proposal->name << " " << t.proposal->arguments.dump() << "]\n";
  }
  if (t.command) {
    out << "        [command: " << t.command->call.name << " " << t.command->call.arguments.dump()
        << (t.command->ok ? " ok" : " failed: " + t.command->error) << "]\n";
  }
  out.flush();
}

}  // namespace scadas::cli
