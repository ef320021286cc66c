#include "postgres_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace scadas::testing {
namespace {

namespace fs = std::filesystem;

std::string Bin(const char* name) { return std::string(PostgresServer::kBinDir) + "/" + name; }

bool RunningAsRoot() { return geteuid() == 0; }

// Runs argv (no shell), its output appended to `log`; the exit status.
int Run(const std::vector<std::string>& argv, const std::string& log) {
  pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int FreeTcpPort() {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

bool PostgresServer::Installed() { return fs::exists(Bin("initdb")); }

Result<std::unique_ptr<PostgresServer>> PostgresServer::Create() {
  if (!Installed())
    return Status::NotFound(Bin("initdb") + " is missing (apt install postgresql-15)");
  std::unique_ptr<PostgresServer> s(new PostgresServer());
  std::string templ = (fs::temp_directory_path() / "scadas_pg_XXXXXX").string();
  if (mkdtemp(templ.data()) == nullptr) return Status::IOError("mkdtemp " + templ);
  s->dir_ = templ;
  if (Status st = s->InitDb(); !st.ok()) return st;
  // A free port can be taken between probing and binding: try a few.
  Status started;
  for (int attempt = 0; attempt < 5; ++attempt) {
    s->port_ = FreeTcpPort();
    started = s->Start();
    if (started.ok()) return s;
  }
  return started;
}

PostgresServer::~PostgresServer() {
  if (running_) {
    RunAsServerUser({Bin("pg_ctl"), "stop", "-D", dir_ + "/data", "-m", "fast", "-w"});
  }
  std::error_code ec;
  if (!dir_.empty()) fs::remove_all(dir_, ec);
}

Status PostgresServer::RunAsServerUser(const std::vector<std::string>& argv) const {
  std::vector<std::string> full;
  if (RunningAsRoot()) full = {"runuser", "-u", "postgres", "--"};
  full.insert(full.end(), argv.begin(), argv.end());
  int rc = Run(full, dir_ + "/commands.log");
  if (rc != 0) {
    return Status::Unavailable(argv[0] + " exited " + std::to_string(rc) + ":\n" +
                               ReadFile(dir_ + "/commands.log") + Log());
  }
  return Status::Ok();
}

Status PostgresServer::InitDb() {
  if (RunningAsRoot()) {
    passwd* pw = getpwnam("postgres");
    if (pw == nullptr) return Status::NotFound("running as root and there is no postgres user");
    if (chown(dir_.c_str(), pw->pw_uid, pw->pw_gid) != 0) return Status::IOError("chown " + dir_);
  }
  if (Status st = RunAsServerUser({Bin("initdb"), "-D", dir_ + "/data", "-U", "postgres",
                                   "--auth-local=trust", "--auth-host=scram-sha-256", "--no-sync",
                                   "-E", "UTF8", "--locale=C"});
      !st.ok()) {
    return st;
  }
  // Trust only the superuser on the socket (which only this user can reach:
  // the directory is 0700); everyone else, and all TCP, gives a password.
  std::ofstream hba(dir_ + "/data/pg_hba.conf", std::ios::trunc);
  hba << "local all postgres trust\n"
         "local all all scram-sha-256\n"
         "host all all 127.0.0.1/32 scram-sha-256\n";
  std::ofstream conf(dir_ + "/data/postgresql.conf", std::ios::app);
  conf << "\nlisten_addresses = '127.0.0.1'\n"
          "unix_socket_directories = '"
       << dir_
       << "'\n"
          "fsync = off\n"
          "max_connections = 60\n";
  return Status::Ok();
}

Status PostgresServer::Start() {
  Status st = RunAsServerUser({Bin("pg_ctl"), "start", "-D", dir_ + "/data", "-w", "-t", "60", "-l",
                               dir_ + "/server.log", "-o", "-p " + std::to_string(port_)});
  running_ = st.ok();
  return st;
}

Status PostgresServer::Kill() {
  Status st =
      RunAsServerUser({Bin("pg_ctl"), "stop", "-D", dir_ + "/data", "-m", "immediate", "-w"});
  if (st.ok()) running_ = false;
  return st;
}

std::string PostgresServer::SuperuserConninfo(const std::string& dbname) const {
  return "host=" + dir_ + " port=" + std::to_string(port_) + " user=postgres dbname=" + dbname;
}

std::string PostgresServer::TcpUrl(const std::string& user, const std::string& password,
                                   const std::string& dbname, int port) const {
  std::string auth = password.empty() ? user : user + ":" + password;
  return "postgresql://" + auth + "@127.0.0.1:" + std::to_string(port ? port : port_) + "/" +
         dbname;
}

std::string PostgresServer::Log() const { return ReadFile(dir_ + "/server.log"); }

}  // namespace scadas::testing
