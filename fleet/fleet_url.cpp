#include "scadas/fleet/fleet_url.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

namespace scadas {
namespace {

// postgresql://user:PASSWORD@host  (group 1: up to the colon, 2: the password)
const std::regex& UserInfoPassword() {
  static const std::regex re(R"((postgres(?:ql)?://[^:@/\s]*):([^@\s]*)@)", std::regex::icase);
  return re;
}
// password=VALUE in a URI query or a conninfo, VALUE quoted or bare.
const std::regex& PasswordParam() {
  static const std::regex re(R"((password\s*=\s*)('(?:[^'\\]|\\.)*'|[^\s&]*))", std::regex::icase);
  return re;
}

std::string PercentDecode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      unsigned v = 0;
      if (std::sscanf(s.substr(i + 1, 2).c_str(), "%2x", &v) == 1) {
        out += static_cast<char>(v);
        i += 2;
        continue;
      }
    }
    out += s[i];
  }
  return out;
}

void ReplaceAll(std::string* text, const std::string& what, const std::string& with) {
  if (what.empty()) return;
  for (size_t at = text->find(what); at != std::string::npos;
       at = text->find(what, at + with.size())) {
    text->replace(at, what.size(), with);
  }
}

}  // namespace

std::optional<std::string> FleetUrlFrom(const std::string& flag) {
  if (!flag.empty()) return flag;
  const char* env = std::getenv(kFleetUrlEnv);
  if (env != nullptr && *env != '\0') return std::string(env);
  return std::nullopt;
}

std::string RedactUrl(const std::string& url) {
  std::string out = std::regex_replace(url, UserInfoPassword(), "$1:***@");
  return std::regex_replace(out, PasswordParam(), "$1***");
}

std::string FleetTarget(const std::string& url) {
  static const std::regex user_info(R"((postgres(?:ql)?://)[^@/\s]*@)", std::regex::icase);
  static const std::regex credential(
      R"((^|[\s?&])(user|password)\s*=\s*('(?:[^'\\]|\\.)*'|[^\s&]*))", std::regex::icase);
  std::string out = std::regex_replace(url, user_info, "$1");
  out = std::regex_replace(out, credential, "$1");
  // Tidy what dropping parameters leaves: "?&a=1", "a=1&&b", a trailing "?".
  static const std::regex tidy_query(R"(\?&+)"), tidy_amps(R"(&&+)"), tidy_end(R"([?&\s]+$)"),
      tidy_spaces(R"(\s\s+)");
  out = std::regex_replace(out, tidy_query, "?");
  out = std::regex_replace(out, tidy_amps, "&");
  out = std::regex_replace(out, tidy_end, "");
  out = std::regex_replace(out, tidy_spaces, " ");
  while (!out.empty() && out.front() == ' ') out.erase(0, 1);
  return out;
}

std::string PasswordInUrl(const std::string& url) {
  std::smatch m;
  if (std::regex_search(url, m, UserInfoPassword())) return PercentDecode(m[2].str());
  if (std::regex_search(url, m, PasswordParam())) {
    std::string v = m[2].str();
    if (v.size() >= 2 && v.front() == '\'') v = v.substr(1, v.size() - 2);
    return PercentDecode(v);
  }
  return "";
}

Result<std::optional<std::string>> PasswordFromFile() {
  const char* path = std::getenv(kFleetPasswordFileEnv);
  if (path == nullptr || *path == '\0') return std::optional<std::string>();
  struct stat st {};
  if (stat(path, &st) != 0) {
    return Status::IOError(std::string(kFleetPasswordFileEnv) + ": cannot read " + path);
  }
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    return Status::FailedPrecondition(std::string(kFleetPasswordFileEnv) + ": " + path +
                                      " is readable by group or others; chmod 600 it");
  }
  std::ifstream in(path);
  if (!in) return Status::IOError(std::string(kFleetPasswordFileEnv) + ": cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string pw = ss.str();
  while (!pw.empty() && (pw.back() == '\n' || pw.back() == '\r')) pw.pop_back();
  return std::optional<std::string>(pw);
}

std::string ScrubSecret(std::string text, const std::string& secret) {
  ReplaceAll(&text, secret, "***");
  return RedactUrl(text);
}

}  // namespace scadas
