// `radiosity bench EXPERIMENT.json`: runs every point of an experiment's sweep (after one
// unrecorded warm-up run), measures each against the reference, and writes results.csv,
// results.json, summary.md and the plots into the output directory. Format and metrics:
// bench/README.md.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace rad::bench {

struct BenchOptions {
  std::string experimentPath;
  std::string outDir;             // empty: out/bench/<experiment file stem>
  std::string device = "auto";
  std::optional<int> repeat;      // overrides the experiment's "repeat"
  bool quiet = false;             // no progress lines on stderr
  bool replot = false;            // only redraw summary.md and the plots from outDir/results.json
  bool dryRun = false;            // only check the experiment and list its runs on stdout, and
                                  // estimate its time from a short calibration bake per point
  bool calibrate = true;          // --no-calibration: a dry run opens no device, estimates nothing
  std::string command;            // the command line, recorded in results.json
};

extern const char* const kUsage;

// Returns the exit status: 0 ok; 1 a run failed or the sweep was interrupted (what was
// measured is written). Throws InputError for a bad experiment or flags (exit 2).
int runBench(const BenchOptions& options);

// The `radiosity bench` subcommand: parses the flags (args after "bench"), then runBench.
int command(const std::vector<std::string>& args);

}  // namespace rad::bench
