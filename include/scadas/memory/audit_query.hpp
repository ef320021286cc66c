// An audit query as text (a request's fields, a command line's options) read
// into an AuditFilter. The server's /api/memory/audit and `scadas memory
// audit` both read their filters here, so they accept the same values and
// refuse the same ones with the same words.
#pragma once

#include <optional>
#include <string>

#include "scadas/core/clock.hpp"
#include "scadas/core/status.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas {

// Each field as given; nullopt when not given.
struct AuditQueryText {
  std::optional<std::string> weather;  // clear, rain or fog
  std::optional<std::string> road;     // highway or urban
  // An ISO-8601 UTC time or its prefix ("2026-12-01T08:00", "2026-12-01"),
  // or an age before now: "7d", "24h", "30m".
  std::optional<std::string> since;
  std::optional<std::string> decided;  // anything but "0" and "false" is true
  std::optional<std::string> limit;    // 1..10000; default 100
};

inline constexpr int kDefaultAuditLimit = 100;

// kInvalidArgument naming the field and what it takes, e.g. "--weather snow:
// expected clear, rain or fog": `field_prefix` is put before each field's
// name ("--" for the command line, "" for a request). An age in `since` is
// counted back from `clock`'s wall time.
Result<AuditFilter> ParseAuditQuery(const AuditQueryText& query, const std::string& field_prefix,
                                    const Clock& clock = Clock::Real());

}  // namespace scadas
