#include "http_transport.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <mutex>

namespace scadas::http {
namespace {

struct BodySink {
  Reply* reply;
  CURL* curl;
  const BodyPiece* on_body;
};

size_t OnBody(char* data, size_t size, size_t n, void* user) {
  auto* sink = static_cast<BodySink*>(user);
  sink->reply->body.append(data, size * n);
  if (*sink->on_body) {
    if (sink->reply->status == 0)
      curl_easy_getinfo(sink->curl, CURLINFO_RESPONSE_CODE, &sink->reply->status);
    (*sink->on_body)(std::string_view(data, size * n), *sink->reply);
  }
  return size * n;
}

size_t OnHeader(char* data, size_t size, size_t n, void* user) {
  std::string line(data, size * n);
  auto* reply = static_cast<Reply*>(user);
  std::string lower = line;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  auto value = [](const std::string& l) {
    std::string v = l.substr(l.find(':') + 1);
    v.erase(0, v.find_first_not_of(" \t"));
    while (!v.empty() && (v.back() == '\r' || v.back() == '\n' || v.back() == ' ')) v.pop_back();
    return v;
  };
  // Retry-After in seconds; OpenAI also sends retry-after-ms.
  if (lower.rfind("retry-after-ms:", 0) == 0) {
    reply->retry_after_s = std::atof(value(line).c_str()) / 1000.0;
  } else if (lower.rfind("retry-after:", 0) == 0 && !reply->retry_after_s) {
    std::string v = value(line);
    char* end = nullptr;
    double s = std::strtod(v.c_str(), &end);
    if (end != v.c_str()) reply->retry_after_s = s;
  } else if (lower.rfind("content-type:", 0) == 0) {
    reply->content_type = value(lower);
  }
  return size * n;
}

// Called by libcurl while the exchange runs (often while bytes flow, about
// once a second while it waits): non-zero aborts it.
int OnProgress(void* user, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
  const auto* cancel = static_cast<const std::atomic<bool>*>(user);
  return cancel->load() ? 1 : 0;
}

}  // namespace

void GlobalInit() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

Reply Exchange(const std::string& url, const std::vector<std::string>& headers,
               const std::optional<std::string>& body, long timeout_ms, const BodyPiece& on_body,
               const std::atomic<bool>* cancel) {
  GlobalInit();
  Reply reply;
  auto t0 = std::chrono::steady_clock::now();
  CURL* curl = curl_easy_init();
  if (curl == nullptr) {
    reply.curl = CURLE_FAILED_INIT;
    reply.curl_error = "curl_easy_init failed";
    return reply;
  }
  curl_slist* list = nullptr;
  for (const auto& h : headers) list = curl_slist_append(list, h.c_str());
  char error[CURL_ERROR_SIZE] = {0};
  curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl, CURLOPT_HTTPHEADER, list);
  if (body) {
    curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body->c_str());
    curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body->size()));
  }
  curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, timeout_ms);
  curl_easy_setopt(curl, CURLOPT_CONNECTTIMEOUT_MS, std::min(timeout_ms, 10000L));
  curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, OnBody);
  BodySink sink{&reply, curl, &on_body};
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, &sink);
  curl_easy_setopt(curl, CURLOPT_HEADERFUNCTION, OnHeader);
  curl_easy_setopt(curl, CURLOPT_HEADERDATA, &reply);
  curl_easy_setopt(curl, CURLOPT_ERRORBUFFER, error);
  if (cancel != nullptr) {
    curl_easy_setopt(curl, CURLOPT_NOPROGRESS, 0L);
    curl_easy_setopt(curl, CURLOPT_XFERINFOFUNCTION, OnProgress);
    curl_easy_setopt(curl, CURLOPT_XFERINFODATA, const_cast<std::atomic<bool>*>(cancel));
  }
  reply.curl = curl_easy_perform(curl);
  if (reply.curl == CURLE_OK) {
    curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &reply.status);
  } else {
    reply.curl_error = error[0] ? error : curl_easy_strerror(reply.curl);
  }
  curl_slist_free_all(list);
  curl_easy_cleanup(curl);
  reply.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return reply;
}

}  // namespace scadas::http
