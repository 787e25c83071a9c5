#include "il/apps/command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

namespace il::apps {
namespace {

void addCommonOptions(CLI::App* cmd, CommonOptions& common) {
  cmd->add_option("--threads", common.threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  // Digits only: CLI11 converts "-1" to 2^64 - 1 for an unsigned option.
  const CLI::Validator seedDigits(
      [](std::string& s) -> std::string {
        const bool digits = !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
        return digits ? "" : "must be an integer from 0 to 18446744073709551615, got '" + s + "'";
      },
      "UINT64");
  cmd->add_option("--seed", common.seed,
                  "Random seed (overrides the scene's; no effect on commands that only read "
                  "signatures)")
      ->check(seedDigits);
  cmd->add_flag("-q,--quiet", common.quiet, "No progress output");
}

/// Stage progress on stderr. On a terminal one line per stage, rewritten in place:
/// "capture [#########-----------]  45%  12 s, about 15 s left"; otherwise (a log file, a
/// pipe, a batch system) a plain line every 10 %, with the same times. The time left is the
/// stage's own rate so far, shown once 2 % and a second have passed.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}

  void operator()(std::string_view stage, double fraction) {
    if (quiet_) return;
    const int percent = static_cast<int>(std::floor(fraction * 100.0 + 1e-9));
    const auto now = std::chrono::steady_clock::now();
    if (stage != stage_) {
      if (tty_ && !stage_.empty() && lastPrinted_ < 100) std::cerr << "\n";
      stage_ = stage;
      start_ = now;
      lastPrinted_ = -100;
    }
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (tty_) {
      if (percent == lastPrinted_) return;
      const int filled = std::clamp(percent / 5, 0, 20);
      std::cerr << "\r" << stage << " [" << std::string(filled, '#')
                << std::string(20 - filled, '-') << "] " << std::setw(3) << percent << "%  "
                << times(fraction, elapsed) << "\x1b[K" << std::flush;
      if (percent >= 100) std::cerr << "\n";
      lastPrinted_ = percent;
    } else if (elapsed < 1.0 && lastPrinted_ < 0) {
      return;  // a log gets no lines for stages that end within a second
    } else if (percent >= lastPrinted_ + 10 || (percent == 100 && lastPrinted_ != 100)) {
      std::cerr << stage << " " << percent << "%  " << times(fraction, elapsed) << "\n";
      lastPrinted_ = percent;
    }
  }

 private:
  static std::string seconds(double s) {
    char text[32];
    if (s < 60) {
      std::snprintf(text, sizeof text, "%.0f s", s);
    } else {
      std::snprintf(text, sizeof text, "%d min %02d s", static_cast<int>(s / 60),
                    static_cast<int>(s) % 60);
    }
    return text;
  }
  static std::string times(double fraction, double elapsed) {
    std::string out = seconds(elapsed);
    if (fraction >= 0.02 && fraction < 1.0 && elapsed >= 1.0) {
      out += ", about " + seconds(elapsed * (1.0 - fraction) / fraction) + " left";
    }
    return out;
  }

  bool quiet_, tty_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
  int lastPrinted_ = -100;
};

}  // namespace

CLI::App* CommandSet::add(const std::string& name, const std::string& description,
                          std::function<void()> action) {
  return add(&app_, name, description, std::move(action));
}

CLI::App* CommandSet::add(CLI::App* parent, const std::string& name, const std::string& description,
                          std::function<void()> action) {
  CLI::App* cmd = parent->add_subcommand(name, description);
  addCommonOptions(cmd, common_);
  actions_.emplace_back(cmd, std::move(action));
  return cmd;
}

bool CommandSet::runChosen() const {
  // Nested subcommands come after their parents, so the last parsed one is the deepest.
  const std::function<void()>* chosen = nullptr;
  for (const auto& [cmd, action] : actions_) {
    if (cmd->parsed()) chosen = &action;
  }
  if (!chosen) return false;
  (*chosen)();
  return true;
}

std::string formatSeconds(double s) {
  char buf[32];
  if (s < 120) {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  } else if (s < 7200) {
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  }
  return buf;
}

ProgressFn makeProgressPrinter(bool quiet) {
  auto printer = std::make_shared<ProgressPrinter>(quiet);
  return [printer](std::string_view stage, double fraction) { (*printer)(stage, fraction); };
}

}  // namespace il::apps
