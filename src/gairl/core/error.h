// Error types: every failure a user can cause is one of these, with a message that names the
// file, key or field at fault and the value that was expected.
#pragma once

#include <stdexcept>
#include <string>

namespace gairl {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An action outside the environment's action space (wrong index, length, NaN, infinity).
class InvalidAction : public Error {
 public:
  using Error::Error;
};

// step() after the episode ended without reset(), and similar misuse of an object's life cycle.
class InvalidState : public Error {
 public:
  using Error::Error;
};

// A bad option, setting or command-line value.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// A file that cannot be read or written, or whose content is malformed.
class IoError : public Error {
 public:
  using Error::Error;
};

// A learner whose losses or weights stopped being finite (a learning rate far too high, …); the
// message names the agent, the step and the quantity. Training stops before anything of the
// diverged state is saved.
class TrainingDiverged : public Error {
 public:
  using Error::Error;
};

// Tensor or matrix shapes that do not fit together; the message states both shapes.
class ShapeError : public Error {
 public:
  using Error::Error;
};

}  // namespace gairl
