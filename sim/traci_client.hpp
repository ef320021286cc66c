// A small TraCI client over TCP and the SUMO process it talks to (private to sim/).
//
// TraciClient speaks the documented binary protocol (sumo.dlr.de/docs/TraCI)
// for what the bridge needs: it owns the socket and the request/response
// exchange, traci_codec.hpp builds and parses the bytes. Every call returns a
// Status/Result, never throws; a malformed reply is kInternal.
// A closed or reset connection (sumo died) is kUnavailable with a message
// saying so; an error reply from SUMO is kInvalidArgument with SUMO's text.
// Not thread-safe: one caller at a time.
//
// SumoProcess starts `sumo` on a free --remote-port, connects, and kills and
// reaps it on destruction. A missing binary is kNotFound; a sumo that exits
// before accepting the connection is kUnavailable with the tail of its log.
#pragma once

#include <sys/types.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"
#include "traci_codec.hpp"

namespace scadas::sim {

class TraciClient {
 public:
  // Connects to a TraCI server; one attempt. kUnavailable when refused.
  static Result<std::unique_ptr<TraciClient>> Connect(const std::string& host, int port,
                                                      double io_timeout_s = 10);
  ~TraciClient();
  TraciClient(const TraciClient&) = delete;
  TraciClient& operator=(const TraciClient&) = delete;

  using Version = traci::Version;
  Result<Version> GetVersion();
  // Advances to target_s (0: one step).
  Status SimulationStep(double target_s = 0);
  Result<double> GetTime();

  Result<std::vector<std::string>> GetVehicleIds();
  Result<double> GetVehicleDouble(int variable, const std::string& id);
  Result<int> GetVehicleInt(int variable, const std::string& id);
  Result<std::string> GetVehicleString(int variable, const std::string& id);
  Result<Position2D> GetVehiclePosition(const std::string& id);
  // The vehicle ahead within `lookahead_m`, or nullopt when there is none.
  Result<std::optional<Leader>> GetLeader(const std::string& id, double lookahead_m);
  Result<double> GetLaneMaxSpeed(const std::string& lane_id);

  Status SetVehicleDouble(int variable, const std::string& id, double value);
  Status SetVehicleInt(int variable, const std::string& id, int value);
  Status SetSpeed(const std::string& id, double mps);  // -1 gives control back
  Status SetMaxSpeed(const std::string& id, double mps);
  Status SetTau(const std::string& id, double seconds);
  Status SetLaneChangeMode(const std::string& id, int mode);
  Status SetSpeedMode(const std::string& id, int mode);
  // Moves to lane `lane` of the current edge and keeps to it for `duration_s`.
  Status ChangeLane(const std::string& id, int lane, double duration_s);

  // Sends close and shuts the socket; later calls are kFailedPrecondition.
  Status Close();
  bool connected() const { return fd_ >= 0; }

 private:
  explicit TraciClient(int fd) : fd_(fd) {}
  // Sends one encoded message holding command `cmd` and returns the reply's
  // bytes after the status command, checking the status for `cmd`.
  Result<std::string> Exchange(int cmd, const std::string& message);
  // For get commands: checks the response id, variable and object id and
  // returns the typed value's bytes (type byte first).
  Result<std::string> Get(int cmd, int response, int variable, const std::string& id,
                          const std::string& param = "");
  // Get for a vehicle variable (an empty id for the domain's own, e.g. the id list).
  Result<std::string> GetVehicle(int variable, const std::string& id,
                                 const std::string& param = "");
  // Reads exactly n bytes; on a dead or silent peer, Broken.
  Status ReadExact(std::size_t n, std::string* into);
  // Closes the socket and says SUMO is gone (kUnavailable).
  Status Broken(const std::string& what);

  int fd_ = -1;
};

struct SumoLaunch {
  std::string binary = "sumo";
  std::vector<std::string> args;  // e.g. {"-c", "x.sumocfg"}; port flags are added
  double start_timeout_s = 15;
  std::string log_path;  // sumo's stdout+stderr; empty: a file in the temp dir
};

class SumoProcess {
 public:
  static Result<std::unique_ptr<SumoProcess>> Start(const SumoLaunch& launch);
  ~SumoProcess();  // closes the client, kills and reaps sumo
  SumoProcess(const SumoProcess&) = delete;
  SumoProcess& operator=(const SumoProcess&) = delete;

  TraciClient& client() { return *client_; }
  pid_t pid() const { return pid_; }
  int port() const { return port_; }
  // False once the process exited (reaps it); then exit_description() says how.
  bool Alive();
  std::string exit_description() const { return exit_; }
  // The last lines of sumo's log (for error messages).
  std::string LogTail(std::size_t max_chars = 600) const;
  // Sends SIGKILL (tests use it to simulate a crash).
  void Kill();

 private:
  SumoProcess() = default;
  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_path_;
  std::string exit_;
  std::unique_ptr<TraciClient> client_;
};

// A TCP port on 127.0.0.1 free right now (the kernel's pick).
Result<int> FreeTcpPort();

}  // namespace scadas::sim
