// Where the shared real-data folder is: road photos with LABELS.csv, SUMO
// scenarios and OpenAI reference payloads that nobody on the project wrote.
// It is not part of the repository; $SCADAS_REALDATA names it (CI sets it).
// Header-only: tests, eval and the CLI all ask the same question.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <optional>

namespace scadas {

// The folder $SCADAS_REALDATA names, or nullopt when it is unset, empty or
// not a folder (callers skip what needs it and say so).
inline std::optional<std::filesystem::path> RealDataDir() {
  const char* env = std::getenv("SCADAS_REALDATA");
  if (env == nullptr || *env == '\0') return std::nullopt;
  std::error_code ec;
  if (!std::filesystem::is_directory(env, ec)) return std::nullopt;
  return std::filesystem::path(env);
}

// What a skipped test or report section says.
inline constexpr const char* kNoRealData =
    "the real-data folder is not here (set SCADAS_REALDATA to it)";

}  // namespace scadas
