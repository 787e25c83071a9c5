// The `landscape` command line with one more driver type: every command (run, dataset,
// compare, retrieve, ...) now accepts scenes whose drivers say "type": "vortex".
//
//   vortex run vortex_cup.json -o out/vortex
#include "il/apps/cli.h"
#include "vortex_driver.h"

int main(int argc, char** argv) {
  il::scenes::DriverRegistry drivers;
  registerVortex(drivers);
  return il::apps::runCli(argc, argv, drivers);
}
