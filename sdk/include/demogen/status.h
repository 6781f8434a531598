// demogen/status.h: the one error vocabulary at every plugin boundary.
//
// Interface methods return Status or Expected<T>; nothing a plugin throws is allowed to
// cross into the host (the host's wrappers catch it anyway and name the plugin).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "demogen/export.h"

namespace demogen {
inline namespace v1 {

/// Canonical error codes (Abseil's subset).
enum class StatusCode : int {
  kOk = 0,
  kCancelled = 1,
  kInvalidArgument = 3,
  kNotFound = 5,
  kAlreadyExists = 6,
  kFailedPrecondition = 9,
  kOutOfRange = 11,
  kUnimplemented = 12,
  kInternal = 13,
  kUnavailable = 14,
  kDataLoss = 15,
};

/// Name of a code as it appears in messages ("INVALID_ARGUMENT").
DEMOGEN_API std::string_view StatusCodeName(StatusCode code);

/// A code and a message. Copyable and movable.
class [[nodiscard]] DEMOGEN_API Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  /// "INVALID_ARGUMENT: message" (or "OK").
  std::string ToString() const;

  /// Returns a copy whose message is `prefix + ": " + message`.
  Status WithPrefix(std::string_view prefix) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status OkStatus() { return {}; }
inline Status InvalidArgumentError(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status NotFoundError(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status FailedPreconditionError(std::string m) { return {StatusCode::kFailedPrecondition, std::move(m)}; }
inline Status OutOfRangeError(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
inline Status UnimplementedError(std::string m) { return {StatusCode::kUnimplemented, std::move(m)}; }
inline Status InternalError(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
inline Status UnavailableError(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
inline Status DataLossError(std::string m) { return {StatusCode::kDataLoss, std::move(m)}; }
inline Status AlreadyExistsError(std::string m) { return {StatusCode::kAlreadyExists, std::move(m)}; }

/// A value or a non-OK Status. Copyable and movable when T is.
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : data_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit by design
  Expected(Status status) : data_(std::in_place_index<1>, std::move(status)) {  // NOLINT
    if (std::get<1>(data_).ok()) {
      data_.template emplace<1>(StatusCode::kInternal, "Expected constructed from an OK status");
    }
  }

  bool ok() const { return data_.index() == 0; }
  explicit operator bool() const { return ok(); }

  /// The error; OkStatus() when a value is held.
  Status status() const { return ok() ? OkStatus() : std::get<1>(data_); }

  T& value() & { return std::get<0>(data_); }
  const T& value() const& { return std::get<0>(data_); }
  T&& value() && { return std::get<0>(std::move(data_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace v1
}  // namespace demogen

/// Returns early from the enclosing function when `expr` (a Status) is not OK.
#define DEMOGEN_RETURN_IF_ERROR(expr)                \
  do {                                               \
    ::demogen::Status demogen_status_ = (expr);      \
    if (!demogen_status_.ok()) return demogen_status_; \
  } while (false)

#define DEMOGEN_CONCAT_INNER_(a, b) a##b
#define DEMOGEN_CONCAT_(a, b) DEMOGEN_CONCAT_INNER_(a, b)

/// `DEMOGEN_ASSIGN_OR_RETURN(auto x, MakeX());` binds the value or returns the error.
#define DEMOGEN_ASSIGN_OR_RETURN(lhs, expr) \
  DEMOGEN_ASSIGN_OR_RETURN_IMPL_(DEMOGEN_CONCAT_(demogen_expected_, __LINE__), lhs, expr)
#define DEMOGEN_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                   \
  if (!tmp.ok()) return tmp.status();                  \
  lhs = std::move(tmp).value()
