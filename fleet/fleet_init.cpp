#include "scadas/fleet/fleet_init.hpp"

#include <random>

#include "fleet_connect.hpp"
#include "fleet_schema.hpp"

namespace scadas {
namespace {

// 20 characters of [A-Za-z0-9] (~119 bits), so the line can be pasted as is.
std::string FreshPassword() {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  std::random_device rd;
  std::uniform_int_distribution<int> pick(0, sizeof kAlphabet - 2);
  std::string pw;
  for (int i = 0; i < 20; ++i) pw += kAlphabet[pick(rd)];
  return pw;
}

const std::string& LoginFor(const FleetInitOptions& o, const std::string& kind) {
  if (kind == "car") return o.car;
  if (kind == "driver") return o.driver;
  return o.operator_login;
}

// What is missing for `login` to work as `group`: the role, its membership
// and, for a driver, its fleet_drivers row.
Result<FleetLogin> PlanLogin(PgConnection& conn, const FleetRoleGroup& g,
                             const std::string& login) {
  FleetLogin l{g.kind, g.role, g.what, login, false, {}};
  Result<PgResult> r = conn.Query(
      "SELECT EXISTS (SELECT FROM pg_roles WHERE rolname = $1), "
      "EXISTS (SELECT FROM pg_roles WHERE rolname = $1) AND pg_has_role($1, $2, 'MEMBER'), "
      "EXISTS (SELECT FROM fleet_drivers WHERE role_name = $1)",
      {login, std::string(g.role)});
  if (!r.ok()) return r.status();
  const bool role = r->Get(0, 0) == "t", member = r->Get(0, 1) == "t";
  const bool mapped = r->Get(0, 2) == "t";
  if (!role) {
    l.sql.push_back("CREATE ROLE " + login + " LOGIN PASSWORD '" + FreshPassword() + "' IN ROLE " +
                    g.role + ";");
  } else if (!member) {
    l.sql.push_back("GRANT " + std::string(g.role) + " TO " + login + ";");
  }
  if (l.kind == "driver" && !mapped) {
    l.sql.push_back("INSERT INTO fleet_drivers (role_name, driver) VALUES ('" + login + "', '" +
                    login + "');");
  }
  l.exists = l.sql.empty();
  return l;
}

}  // namespace

Status ValidFleetLoginName(const std::string& name) {
  bool ok = !name.empty() && name.size() <= 63 && name[0] >= 'a' && name[0] <= 'z';
  for (char c : name) ok = ok && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_');
  if (ok) return Status::Ok();
  return Status::InvalidArgument("login name '" + name +
                                 "': 1-63 of a-z 0-9 _, starting with a letter");
}

Result<FleetInitReport> InitFleet(const std::string& url, const FleetInitOptions& o) {
  for (const FleetRoleGroup& g : kFleetRoleGroups) {
    if (Status s = ValidFleetLoginName(LoginFor(o, g.kind)); !s.ok()) return s;
  }
  Result<std::unique_ptr<PgConnection>> conn = ConnectFleet(url);
  if (!conn.ok()) return conn.status();
  FleetInitReport report;
  Result<int> before = FleetSchemaVersion(**conn);
  if (!before.ok()) return before.status();
  report.version_before = *before;
  Result<PgResult> user = (*conn)->Query(
      "SELECT current_user, coalesce((SELECT pg_has_role(current_user, c.relowner, 'MEMBER') "
      "FROM pg_class c WHERE c.oid = to_regclass('fleet_schema_version')), true)");
  if (!user.ok()) return user.status();
  report.user = user->Get(0, 0);
  // A car's login on a current schema would otherwise hear "up to date" and
  // then fail on the owner's tables: say who runs this.
  if (user->Get(0, 1) != "t") {
    return Status::FailedPrecondition(
        "scadas fleet init runs as the fleet database's owner or a "
        "superuser; the login " +
        report.user + " is neither");
  }
  if (Status s = MigrateFleetSchema(**conn); !s.ok()) return s;
  Result<int> after = FleetSchemaVersion(**conn);
  if (!after.ok()) return after.status();
  report.version = *after;
  for (const FleetRoleGroup& g : kFleetRoleGroups) {
    Result<FleetLogin> l = PlanLogin(**conn, g, LoginFor(o, g.kind));
    if (!l.ok()) return l.status();
    report.logins.push_back(std::move(*l));
  }
  return report;
}

}  // namespace scadas
