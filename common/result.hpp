// Expected-style result for failures that are part of normal operation
// (a missing file, a corrupt stream, a bad config value).
//
// Why hand-written: std::expected is C++23 and Debian 12 packages no
// tl::expected; this is the small subset the project uses.
#pragma once

#include <string>
#include <utility>
#include <variant>

#include "common/check.hpp"

namespace toonface {

// One failure, already phrased for a human: "FILE: problem".
struct Error {
  std::string message;
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : state_(std::move(error)) {}  // NOLINT

  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  // Requires ok().
  T& value() & {
    TOONFACE_CHECK(ok(), "Result::value() on an error: " + error().message);
    return std::get<T>(state_);
  }
  const T& value() const& {
    TOONFACE_CHECK(ok(), "Result::value() on an error: " + error().message);
    return std::get<T>(state_);
  }
  T&& value() && {
    TOONFACE_CHECK(ok(), "Result::value() on an error: " + error().message);
    return std::get<T>(std::move(state_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  // Requires !ok().
  const Error& error() const {
    TOONFACE_CHECK(!ok(), "Result::error() on a value");
    return std::get<Error>(state_);
  }

 private:
  std::variant<T, Error> state_;
};

// A result with no value: success or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), failed_(true) {}  // NOLINT
  static Status success() { return {}; }

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  // Requires !ok().
  const Error& error() const {
    TOONFACE_CHECK(failed_, "Status::error() on success");
    return error_;
  }

 private:
  Error error_;
  bool failed_ = false;
};

}  // namespace toonface
