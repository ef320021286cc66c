// Subcommands whose issue has not landed yet. Each says so and exits 2, so a
// script can tell "not built" from "ran and failed".
#include <iostream>

#include "cli_common.hpp"

namespace scadas::cli {

void RegisterPlaceholders(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>* runners) {
  struct Planned {
    const char* name;
    const char* what;
  };
  static const Planned kPlanned[] = {
      {"serve", "Serve the driver's browser page over HTTP and WebSocket"},
  };
  for (const Planned& p : kPlanned) {
    CLI::App* sub = app.add_subcommand(p.name, std::string(p.what) + " (not built yet)");
    sub->prefix_command();  // accept any arguments until the real command lands
    sub->allow_extras();
    sub->fallthrough(false);
    std::string name = p.name;
    runners->emplace_back(sub, [name] {
      std::cerr << "scadas " << name << ": not built yet\n";
      return kExitBadInput;
    });
  }
}

}  // namespace scadas::cli
