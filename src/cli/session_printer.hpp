// How a turn is shown on a terminal or as a JSON line (private to src/cli).
#pragma once

#include <iostream>

#include "scadas/core/turn_trace.hpp"

namespace scadas::cli {

// One TurnTrace JSON line when json, else "you> ..." / "scadas> ..." lines.
// The bracketed lines under a reply (memory, pending, command).
void PrintTurnDetails(const TurnTrace& t, std::ostream& out);
void PrintTurn(const TurnTrace& trace, bool json, std::ostream& out);

}  // namespace scadas::cli
