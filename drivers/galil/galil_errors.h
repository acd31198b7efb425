#pragma once
/// @file
/// The errors of the Galil link. Every one is a GalilError (a
/// std::runtime_error) whose message names the command, the controller's
/// address where known, and what went wrong, so that a run that stops on one
/// says why.

#include <stdexcept>
#include <string>

namespace armguard::drivers {

/// Base of every error of the Galil link.
class GalilError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A malformed reply (garbage, overlong, wrong field count, not a number),
/// or bytes the controller sent unasked.
class GalilProtocolError : public GalilError {
 public:
  using GalilError::GalilError;
};

/// No reply (or no connection) within the allowed time.
class GalilTimeoutError : public GalilError {
 public:
  using GalilError::GalilError;
};

/// The connection could not be made, or was closed or reset by the peer.
class GalilConnectionError : public GalilError {
 public:
  using GalilError::GalilError;
};

/// The controller answered '?'. Carries the command and what TC1 said
/// (code and text, e.g. 1 "Unrecognized command"); code is -1 when TC1
/// itself could not be read.
class GalilCommandRejected : public GalilError {
 public:
  /// `message` becomes what().
  GalilCommandRejected(std::string command, int code, std::string text, const std::string& message)
      : GalilError(message), command_(std::move(command)), code_(code), text_(std::move(text)) {}
  /// The command that was rejected.
  const std::string& command() const { return command_; }
  /// TC1's error code; -1 when TC1 could not be read.
  int code() const { return code_; }
  /// TC1's error text.
  const std::string& text() const { return text_; }

 private:
  std::string command_;
  int code_;
  std::string text_;
};

}  // namespace armguard::drivers
