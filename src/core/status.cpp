#include "scadas/core/status.hpp"

namespace scadas {

std::string Status::ToString() const {
  const char* name = "OK";
  switch (code_) {
    case Code::kOk:
      return "OK";
    case Code::kInvalidArgument:
      name = "invalid argument";
      break;
    case Code::kNotFound:
      name = "not found";
      break;
    case Code::kFailedPrecondition:
      name = "failed precondition";
      break;
    case Code::kOutOfRange:
      name = "out of range";
      break;
    case Code::kUnavailable:
      name = "unavailable";
      break;
    case Code::kDeadlineExceeded:
      name = "deadline exceeded";
      break;
    case Code::kIOError:
      name = "I/O error";
      break;
    case Code::kUnimplemented:
      name = "not built yet";
      break;
    case Code::kInternal:
      name = "internal error";
      break;
  }
  return std::string(name) + ": " + message_;
}

}  // namespace scadas
