#pragma once
// Runs the memdem program and captures its exit status, stdout and stderr (tests of the command line).

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_files.h"

namespace memdem::testing {

struct ProgramResult {
  int status = -1;
  std::string out, err;
};

/// Runs `memdem ARGS` in `dir` (created if needed) with MEMDEM_DATA_PATH pointing at the shared ground motions.
inline ProgramResult run_memdem(const std::string& args, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const std::string cmd = "cd '" + dir.string() + "' && MEMDEM_DATA_PATH='" MEMDEM_SHARED_DIR
                          "/data/ground_motions' '" MEMDEM_EXE "' " + args + " > stdout.txt 2> stderr.txt";
  const int raw = std::system(cmd.c_str());
  ProgramResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = read_text(dir / "stdout.txt");
  r.err = read_text(dir / "stderr.txt");
  return r;
}

/// A fresh scratch folder for one test under the build tree.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / "memdem_tests" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace memdem::testing
