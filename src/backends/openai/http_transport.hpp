// One HTTP exchange over libcurl, shared by the Chat Completions client and
// the server probe of `scadas doctor` (private to src/llm).
#pragma once

#include <curl/curl.h>

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace scadas::http {

struct Reply {
  long status = 0;
  std::string body;
  std::string content_type;  // lower case, e.g. "text/event-stream"
  std::optional<double> retry_after_s;
  CURLcode curl = CURLE_OK;
  std::string curl_error;
  double seconds = 0;  // the whole exchange, connection included
};

// POSTs `body` (or GETs when `body` is null) with `headers`; a timeout or a
// refused connection is in Reply::curl, never an exception.
// `on_body`, when set, sees each piece of the body as it arrives, with the
// reply's status and headers so far (a stream is read while it comes); the
// whole body is in Reply::body either way.
// `cancel`, when set and true, ends the exchange as a timeout does (the
// connection is closed, which tells a server to stop generating).
using BodyPiece = std::function<void(std::string_view piece, const Reply& so_far)>;
Reply Exchange(const std::string& url, const std::vector<std::string>& headers,
               const std::optional<std::string>& body, long timeout_ms,
               const BodyPiece& on_body = nullptr, const std::atomic<bool>* cancel = nullptr);

// curl_global_init is not thread-safe; every caller goes through this once.
void GlobalInit();

}  // namespace scadas::http
