#pragma once
//! The small set of exception types Patina throws (docs/style.md, "Errors").
//! A message says where, what, the bad value and the likely fix.
#include <stdexcept>
#include <string>

namespace patina {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
//! Graph files and command-line overrides; messages start with `file:line:col: `.
struct ConfigError : Error {
  using Error::Error;
};
//! Structural problems of a graph (cycles, type mismatches) and failed runs.
struct GraphError : Error {
  using Error::Error;
};
//! Bad meshes, images or other data handed to a node.
struct InvalidInput : Error {
  using Error::Error;
};
//! Files that cannot be read or written, corrupt cache entries.
struct IoError : Error {
  using Error::Error;
};
//! A numerical solve that failed.
struct SolverError : Error {
  using Error::Error;
};

}  // namespace patina
