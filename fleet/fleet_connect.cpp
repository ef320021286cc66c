#include "fleet_connect.hpp"

#include "scadas/fleet/fleet_url.hpp"

namespace scadas {

Result<PgConnectOptions> FleetConnectOptions(const std::string& url,
                                             std::optional<std::string> password) {
  if (url.empty()) return Status::InvalidArgument("no fleet URL (--fleet or SCADAS_FLEET_URL)");
  PgConnectOptions o;
  o.url = url;
  if (password) {
    o.password = std::move(password);
  } else {
    Result<std::optional<std::string>> from_file = PasswordFromFile();
    if (!from_file.ok()) return from_file.status();
    o.password = *from_file;
  }
  return o;
}

Result<std::unique_ptr<PgConnection>> ConnectFleet(const std::string& url) {
  Result<PgConnectOptions> o = FleetConnectOptions(url);
  if (!o.ok()) return o.status();
  return PgConnection::Connect(*o);
}

}  // namespace scadas
