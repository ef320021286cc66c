// Connecting to the fleet with a URL and the password from where the user
// keeps it (fleet_url.hpp): shared by the replicator and the operator's tools.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "pg_connection.hpp"

namespace scadas {

// The URL's connection options with the password resolved: `password` when
// given, else $SCADAS_FLEET_PASSWORD_FILE (refused when others may read it),
// else none (libpq then reads PGPASSWORD / PGPASSFILE, or the URL's own).
Result<PgConnectOptions> FleetConnectOptions(const std::string& url,
                                             std::optional<std::string> password = std::nullopt);

// Connects with FleetConnectOptions(url).
Result<std::unique_ptr<PgConnection>> ConnectFleet(const std::string& url);

}  // namespace scadas
