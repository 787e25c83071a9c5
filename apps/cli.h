#pragma once
/// @file
/// @brief The `landscape` command line as a library call, so that a program embedding the
/// library offers the same commands with its own driver types (examples/custom_driver.cpp).

#include "il/scenes/driver_registry.h"

namespace il::apps {

/// @brief Parses `argv` and runs the chosen subcommand, exactly as the `landscape` tool does
/// (its main() is this call with the built-in driver types).
/// @param drivers driver types scene files may name besides the built-in ones.
/// @return the process exit code: 0 on success (and for --help), 1 on bad input, 2 on a
///         usage error (unknown option, bad option value), 3 on an internal error; every
///         error is one line on stderr.
int runCli(int argc, char** argv, const scenes::DriverRegistry& drivers = {});

}  // namespace il::apps
