#include "il/apps/cli.h"

#include <filesystem>
#include <iostream>
#include <memory>

#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include "il/apps/command.h"
#include "il/core/cpu_features.h"
#include "il/core/error.h"

namespace il::apps {

int runCli(int argc, char** argv, const scenes::DriverRegistry& drivers) {
  CLI::App app{
      "Interaction landscapes: capture, encode and compare object interactions "
      "(Pirk et al., ACM TOG 2017)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("landscape ") + IL_VERSION);
  CommonOptions common;
  common.drivers = drivers;
  CommandSet commands(app, common);
  registerRunCommands(commands);
  registerDatasetCommands(commands);
  registerAnalysisCommands(commands);
  registerSaliencyCommands(commands);
  registerExperimentCommands(commands);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Usage errors are one line and exit code 2, like the other errors' one line and 1.
    std::cerr << "landscape: usage error: " << e.what() << " (see --help)\n";
    return 2;
  }

  try {
    requireCpuSupport();
    std::unique_ptr<tbb::global_control> threadLimit;
    if (common.threads) {
      threadLimit = std::make_unique<tbb::global_control>(
          tbb::global_control::max_allowed_parallelism, *common.threads);
    }
    commands.runChosen();
  } catch (const Error& e) {
    std::cerr << "landscape: error: " << e.what() << "\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // A folder that cannot be created or written is bad input, not a bug: say which.
    std::cerr << "landscape: error: " << e.path1().string() << ": " << e.code().message() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "landscape: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}

}  // namespace il::apps
