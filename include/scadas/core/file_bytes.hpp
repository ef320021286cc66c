// Reading a whole file (frames, replay files, recordings) with errors that
// name the problem: a missing file, a directory, an unreadable one.
#pragma once

#include <string>

#include "scadas/core/status.hpp"

namespace scadas {

Result<std::string> ReadFileBytes(const std::string& path);

}  // namespace scadas
