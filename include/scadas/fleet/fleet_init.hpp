// `scadas fleet init`: the fleet schema created or migrated by the
// database's owner, and the login roles an operator creates next.
//
// Cars may not create tables, so a fleet gets its schema from its owner (a
// superuser, or the owner of the database with CREATEROLE: version 2 creates
// the group roles). InitFleet runs the same migration a replicator runs on
// connect (MigrateFleetSchema: one transaction, under an advisory lock), and
// is idempotent: on a current schema it changes nothing. It then writes out
// the SQL that creates one login per kind of user (a car, a driver, an
// operator) in the group role the schema gives that kind, with a fresh
// random password each, or says the login is there already.
#pragma once

#include <string>
#include <vector>

#include "scadas/core/status.hpp"

namespace scadas {

struct FleetInitOptions {
  // The logins the printed SQL creates: PostgreSQL identifiers (1-63 of
  // a-z 0-9 _, starting with a letter). The driver's login maps to the
  // driver id of the same name (the car's --driver).
  std::string car = "car1";
  std::string driver = "alice";
  std::string operator_login = "ops";
};

struct FleetLogin {
  std::string kind;   // "car", "driver" or "operator"
  std::string group;  // the schema's role it joins, e.g. scadas_fleet_writer
  std::string what;   // who this kind of login is, one line
  std::string login;
  bool exists = false;           // the role is there already, in its group and mapped
  std::vector<std::string> sql;  // what creates (or completes) it; empty when it exists
};

struct FleetInitReport {
  int version_before = 0;          // 0: the database had no fleet schema
  int version = 0;                 // after: kFleetSchemaVersion
  std::string user;                // the role that ran it (current_user)
  std::vector<FleetLogin> logins;  // car, driver, operator
  bool up_to_date() const { return version == version_before; }
};

// kInvalidArgument for a login name that is not a plain identifier.
Status ValidFleetLoginName(const std::string& name);

// Connects to `url` (the password as fleet_connect.hpp resolves it) and
// migrates. kFailedPrecondition when this login may not (the message says
// who can) or the database is newer than this scadas.
Result<FleetInitReport> InitFleet(const std::string& url, const FleetInitOptions& options);

}  // namespace scadas
