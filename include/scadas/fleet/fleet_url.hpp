// The fleet database's address and credentials (issue 18).
//
// The URL comes from `--fleet URL` or SCADAS_FLEET_URL (a libpq URI,
// postgresql://user@host:port/db, or a "key=value" conninfo). The password
// is best kept out of it: libpq reads PGPASSWORD and PGPASSFILE (~/.pgpass)
// itself, and SCADAS_FLEET_PASSWORD_FILE names a file holding it (refused when
// its group or others may read it, as ssh refuses a private key).
//
// No log line or error message carries a password: RedactUrl() for URLs,
// ScrubSecret() for text that may echo one (libpq's own error messages).
#pragma once

#include <optional>
#include <string>

#include "scadas/core/status.hpp"

namespace scadas {

inline constexpr const char* kFleetUrlEnv = "SCADAS_FLEET_URL";
inline constexpr const char* kFleetPasswordFileEnv = "SCADAS_FLEET_PASSWORD_FILE";

// `flag` when not empty, else $SCADAS_FLEET_URL, else nullopt (no fleet).
std::optional<std::string> FleetUrlFrom(const std::string& flag);

// The URL with any password (in the URI's user info, a `password=` query
// parameter or a `password=` conninfo keyword) replaced by "***".
std::string RedactUrl(const std::string& url);

// The URL with no credentials at all (user and password dropped): the name
// the car's outbox records its progress under, stable across users.
std::string FleetTarget(const std::string& url);

// The password in URL form (user info or `password=`), empty when none.
std::string PasswordInUrl(const std::string& url);

// The password from $SCADAS_FLEET_PASSWORD_FILE: nullopt when unset;
// kFailedPrecondition when the file is readable by group or others;
// kIOError when it cannot be read. Trailing newlines are dropped.
Result<std::optional<std::string>> PasswordFromFile();

// `text` with every occurrence of `secret` (when not empty) replaced by "***",
// and any URL or conninfo password in it redacted.
std::string ScrubSecret(std::string text, const std::string& secret);

}  // namespace scadas
