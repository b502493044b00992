#pragma once
/// Error types shared by every part of memdem: bad input (exit 2), numerical failure (exit 3), a run stopped
/// by a signal (exit 128 + signal).

#include <stdexcept>
#include <string>
#include <vector>

namespace memdem {

/// One problem found in an input file: where (file, JSON path like `members[3].section`, or a line) and what.
struct Problem {
  std::string file;     ///< the file the problem is in
  std::string path;     ///< JSON path (`members[3].section`) or `line 17` for text files
  std::string message;  ///< what is wrong, with the value and the expected unit or range
  /// `FILE: PATH: MESSAGE`
  std::string str() const;
};

/// Bad input: one or more problems, all reported together. The program exits with status 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Problem> problems);
  InputError(std::string file, std::string path, std::string message);
  const std::vector<Problem>& problems() const { return problems_; }

 private:
  std::vector<Problem> problems_;
};

/// The run was stopped by SIGINT or SIGTERM (model/run_control.h) at a step boundary: the outputs written so
/// far are valid and the summary says "interrupted". The program exits with 128 + the signal (130, 143).
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& what) : std::runtime_error(what), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Numerical failure (unstable time step, divergence, NaN, Newton not converged): where and when.
/// The program exits with status 3; output written so far stays valid.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace memdem
