#pragma once
// Error types shared by every module. The CLI maps InputError/Error to exit code 1 with one line
// of text; the message must name the file or input at fault.
#include <stdexcept>
#include <string>

namespace livgo {

// A failure the user can act on: bad file, bad value, missing input.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad content in an input file: the message starts with "FILE: " (and ":LINE" where known).
class InputError : public Error {
 public:
  InputError(const std::string& source, const std::string& what)
      : Error(source + ": " + what), source_(source) {}
  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

// Thrown by long-running calls when their CancelToken was set.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

}  // namespace livgo
