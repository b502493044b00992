#pragma once
/// The memdem program: subcommands dem, fem, compare, modal, converge, generate, validate.
/// Exit status: 0 success, 1 other error, 2 bad input, 3 numerical failure, 4 (compare) agreement outside the
/// stated expectation or a reference too coarse to judge it.

namespace memdem::compare {

int run_cli(int argc, char** argv);

}  // namespace memdem::compare
