#pragma once
/// \file
/// The library's two exception types for bad external input. Geometric outcomes (no contact,
/// unreachable pose, collision) are values in result structs, never exceptions.

#include <stdexcept>
#include <string>

namespace toothprep {

/// Bad input data: a mesh that cannot be planned on, an option out of range, a non-rigid registration.
/// The message names the input and the problem.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file that cannot be read or written. The message names the file, the byte offset or line, and the problem.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace toothprep
