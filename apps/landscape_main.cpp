// The `landscape` command-line tool. Each subcommand lives in a cmd_*.cpp beside this file.
#include <iostream>
#include <memory>

#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include "apps/command.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Interaction landscapes: capture, encode and compare object interactions "
      "(Pirk et al., ACM TOG 2017)."};
  app.require_subcommand(1);
  il::apps::CommonOptions common;
  il::apps::CommandSet commands(app, common);
  il::apps::registerRunCommands(commands);
  il::apps::registerDatasetCommands(commands);
  il::apps::registerAnalysisCommands(commands);
  il::apps::registerSaliencyCommands(commands);

  CLI11_PARSE(app, argc, argv);

  try {
    std::unique_ptr<tbb::global_control> threadLimit;
    if (common.threads) {
      threadLimit = std::make_unique<tbb::global_control>(
          tbb::global_control::max_allowed_parallelism, *common.threads);
    }
    commands.runChosen();
  } catch (const il::Error& e) {
    std::cerr << "landscape: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "landscape: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
