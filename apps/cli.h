#pragma once
/// @file
/// @brief The `landscape` command line as a library call, so that a program embedding the
/// library offers the same commands with its own driver types (examples/custom_driver.cpp).

#include "il/scenes/driver_registry.h"

namespace il::apps {

/// @brief Parses `argv` and runs the chosen subcommand, exactly as the `landscape` tool does
/// (its main() is this call with the built-in driver types).
/// @param drivers driver types scene files may name besides the built-in ones.
/// @return the process exit code: 0 on success, 1 on bad input (one line on stderr), 3 on
///         an internal error, CLI11's codes on usage errors.
int runCli(int argc, char** argv, const scenes::DriverRegistry& drivers = {});

}  // namespace il::apps
