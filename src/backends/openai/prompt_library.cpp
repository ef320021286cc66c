#include "scadas/backends/openai/prompt_library.hpp"

#include <filesystem>

#include "scadas/core/file_bytes.hpp"

namespace scadas {
namespace embedded {
const std::map<std::string, std::string>& Prompts();
}

Result<PromptLibrary> PromptLibrary::Load(const std::string& override_dir) {
  PromptLibrary lib;
  lib.files_ = embedded::Prompts();
  if (override_dir.empty()) return lib;
  std::error_code ec;
  if (!std::filesystem::is_directory(override_dir, ec)) {
    return Status::NotFound("prompts directory not found: " + override_dir);
  }
  for (const auto& entry : std::filesystem::directory_iterator(override_dir, ec)) {
    if (!entry.is_regular_file()) continue;
    Result<std::string> text = ReadFileBytes(entry.path().string());
    if (!text.ok()) return text.status();
    lib.files_[entry.path().filename().string()] = std::move(*text);
  }
  return lib;
}

Result<std::string> PromptLibrary::Get(const std::string& name) const {
  auto it = files_.find(name);
  if (it == files_.end()) return Status::NotFound("no prompt file '" + name + "'");
  return it->second;
}

Result<std::string> PromptLibrary::Fill(const std::string& tmpl,
                                        const std::map<std::string, std::string>& values) {
  std::string out;
  out.reserve(tmpl.size());
  size_t pos = 0;
  while (true) {
    size_t open = tmpl.find("{{", pos);
    if (open == std::string::npos) break;
    size_t close = tmpl.find("}}", open + 2);
    if (close == std::string::npos) break;
    std::string key = tmpl.substr(open + 2, close - open - 2);
    auto it = values.find(key);
    if (it == values.end())
      return Status::InvalidArgument("prompt placeholder {{" + key + "}} has no value");
    out.append(tmpl, pos, open - pos);
    out += it->second;
    pos = close + 2;
  }
  out.append(tmpl, pos, std::string::npos);
  return out;
}

}  // namespace scadas
