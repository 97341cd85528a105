// The exception types the library throws; it never prints or exits.
// apps/ maps InvalidInput and IoError to exit status 2 and everything else to 1.
#pragma once

#include <stdexcept>
#include <string>

namespace tetpress {

// The input is malformed or unusable (bad syntax, out-of-range index, open surface, ...).
// what() is one line naming the file (where there is one) and the problem.
class InvalidInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file cannot be opened, read or written.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Meshing could not produce a valid mesh (a bug or a limit of the method, never bad input).
class MeshingFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tetpress
