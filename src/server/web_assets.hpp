// The page's files (web/), embedded at build time by embed_web.cmake.
#pragma once

#include <string>
#include <string_view>

namespace scadas::server {

struct WebAsset {
  const char* content_type;
  std::string_view data;
};

// The asset at `name` ("index.html", "app.js", ...), or null.
const WebAsset* FindWebAsset(const std::string& name);

}  // namespace scadas::server
