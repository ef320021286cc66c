#include "http_wire.hpp"

namespace scadas::server {

nlohmann::json ErrorJson(const std::string& message, const std::string& type) {
  return {{"error", {{"message", message}, {"type", type}}}};
}

Reply JsonReply(int status, const nlohmann::json& j) {
  return {status, "application/json",
          j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), false};
}

Reply ErrorReply(int status, const std::string& message, const std::string& type) {
  return JsonReply(status, ErrorJson(message, type));
}

std::pair<int, std::string> HttpOf(const Status& s) {
  switch (s.code()) {
    case Status::Code::kInvalidArgument:
    case Status::Code::kOutOfRange:
      return {400, "invalid_request_error"};
    case Status::Code::kNotFound:
      return {404, "not_found_error"};
    case Status::Code::kFailedPrecondition:
      return {409, "conflict_error"};
    case Status::Code::kUnavailable:
      return {503, "unavailable_error"};
    case Status::Code::kUnimplemented:
      return {501, "not_implemented_error"};
    default:
      return {500, "internal_error"};
  }
}

Reply StatusReply(const Status& s) {
  auto [code, type] = HttpOf(s);
  return ErrorReply(code, s.message(), type);
}

namespace {

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string UrlDecode(std::string_view s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out += ' ';
    } else if (s[i] == '%' && i + 2 < s.size() && HexValue(s[i + 1]) >= 0 &&
               HexValue(s[i + 2]) >= 0) {
      out += static_cast<char>(HexValue(s[i + 1]) * 16 + HexValue(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

}  // namespace

void SplitTarget(std::string_view target, std::string* path,
                 std::map<std::string, std::string>* query) {
  size_t q = target.find('?');
  *path = UrlDecode(target.substr(0, q));
  if (q == std::string_view::npos) return;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    size_t amp = rest.find('&');
    std::string_view kv = rest.substr(0, amp);
    size_t eq = kv.find('=');
    std::string key = UrlDecode(kv.substr(0, eq));
    std::string value = eq == std::string_view::npos ? "" : UrlDecode(kv.substr(eq + 1));
    if (!key.empty()) (*query)[key] = value;
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
}

bool IsLoopbackHost(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

bool TokenEquals(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace scadas::server
