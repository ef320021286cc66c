#include "session_printer.hpp"

#include <nlohmann/json.hpp>

namespace scadas::cli {

void PrintTurn(const TurnTrace& t, bool json, std::ostream& out) {
  if (json) {
    out << nlohmann::json(t).dump() << "\n";
    out.flush();
    return;
  }
  out << "you>    " << t.utterance << "\n";
  out << "scadas> " << t.response << "\n";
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
