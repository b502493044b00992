// memdem: the command-line program (DESIGN.md, "Command-line contract").
#include "compare/cli.h"
#include "model/run_control.h"

int main(int argc, char** argv) {
  memdem::model::install_stop_handlers();  // SIGINT / SIGTERM: the solvers stop at the next step, exit 130 / 143
  return memdem::compare::run_cli(argc, argv);
}
