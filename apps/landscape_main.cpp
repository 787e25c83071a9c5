// The `landscape` command-line tool: the CLI library with the built-in driver types. Each
// subcommand lives in a cmd_*.cpp beside this file.
#include "il/apps/cli.h"

int main(int argc, char** argv) {
  return il::apps::runCli(argc, argv);
}
