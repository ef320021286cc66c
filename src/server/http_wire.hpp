// The server's wire shapes: a parsed HTTP request, a reply, and the one
// error shape ({"error": {"message", "type"}}) with the HTTP status a Status
// means. Private to src/server.
#pragma once

#include <boost/beast/http.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>

#include "scadas/core/status.hpp"

namespace scadas::server {

struct Reply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  bool close = false;
};

nlohmann::json ErrorJson(const std::string& message, const std::string& type);
Reply JsonReply(int status, const nlohmann::json& j);
Reply ErrorReply(int status, const std::string& message, const std::string& type);
// A Status as the HTTP status and error type it means.
std::pair<int, std::string> HttpOf(const Status& s);
Reply StatusReply(const Status& s);

struct Request {
  std::string method;
  std::string path;
  std::map<std::string, std::string> query;
  std::string body;
  std::string origin;
  std::string host;
  std::string authorization;
};

// "/a%20b?x=1&y" into the decoded path and query parameters.
void SplitTarget(std::string_view target, std::string* path,
                 std::map<std::string, std::string>* query);

template <class Fields>
Request MakeRequest(const boost::beast::http::request<boost::beast::http::string_body, Fields>& r) {
  namespace http = boost::beast::http;
  Request q;
  q.method = std::string(r.method_string());
  SplitTarget(std::string_view(r.target().data(), r.target().size()), &q.path, &q.query);
  q.body = r.body();
  q.origin = std::string(r[http::field::origin]);
  q.host = std::string(r[http::field::host]);
  q.authorization = std::string(r[http::field::authorization]);
  return q;
}

bool IsLoopbackHost(const std::string& host);
// Same-length comparison whose time does not depend on where they differ.
bool TokenEquals(const std::string& a, const std::string& b);

}  // namespace scadas::server
