// Status and Result<T>: the one error type that crosses module boundaries.
//
// Modeled on LevelDB's Status: a fallible call returns a Status (or a Result<T>
// holding either a value or a non-ok Status). Library errors (SQLite, curl,
// TraCI, faiss, ...) are turned into a Status at the edge of the module that
// uses the library, with a message a user can act on. No exceptions cross a
// public API.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace scadas {

class Status {
 public:
  enum class Code {
    kOk = 0,
    kInvalidArgument,     // bad input from a user, a file or a model reply
    kNotFound,            // a file, row or vehicle that does not exist
    kFailedPrecondition,  // e.g. "yes" with nothing pending
    kOutOfRange,          // a value outside the road's or the schema's bounds
    kUnavailable,         // a peer (simulator, LLM endpoint) is down or silent
    kDeadlineExceeded,    // a peer did not answer in the time the caller had
    kIOError,             // disk, socket
    kUnimplemented,       // not built yet
    kInternal,
  };

  Status() = default;  // ok
  static Status Ok() { return {}; }
  static Status InvalidArgument(std::string m) { return {Code::kInvalidArgument, std::move(m)}; }
  static Status NotFound(std::string m) { return {Code::kNotFound, std::move(m)}; }
  static Status FailedPrecondition(std::string m) {
    return {Code::kFailedPrecondition, std::move(m)};
  }
  static Status OutOfRange(std::string m) { return {Code::kOutOfRange, std::move(m)}; }
  static Status Unavailable(std::string m) { return {Code::kUnavailable, std::move(m)}; }
  static Status DeadlineExceeded(std::string m) { return {Code::kDeadlineExceeded, std::move(m)}; }
  static Status IOError(std::string m) { return {Code::kIOError, std::move(m)}; }
  static Status Unimplemented(std::string m) { return {Code::kUnimplemented, std::move(m)}; }
  static Status Internal(std::string m) { return {Code::kInternal, std::move(m)}; }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  // The human-readable message alone (empty when ok).
  const std::string& message() const { return message_; }
  // "<code name>: <message>", or "OK".
  std::string ToString() const;

 private:
  Status(Code c, std::string m) : code_(c), message_(std::move(m)) {}
  Code code_ = Code::kOk;
  std::string message_;
};

// Either a T or a non-ok Status. Constructing from an ok Status is a bug and
// is turned into kInternal so a caller never sees an "ok" Result without value.
template <typename T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit on purpose
  Result(Status s)                           // NOLINT: implicit on purpose
      : v_(s.ok() ? Status::Internal("Result built from an ok Status") : std::move(s)) {}

  bool ok() const { return std::holds_alternative<T>(v_); }
  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(v_);
  }
  T& value() & { return std::get<T>(v_); }
  const T& value() const& { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> v_;
};

}  // namespace scadas
