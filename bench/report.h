// The outputs of an experiment, from its results (the object results.json holds): results.csv,
// summary.md, and PNG plots drawn by gnuplot.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "experiment.h"

namespace rad::bench {

// One point of the sweep over its successful repeats: the median of each metric.
struct Aggregate {
  size_t point = 0;
  OJson values;  // swept key -> value
  size_t runs = 0;
  std::map<std::string, std::optional<double>> median;
};
std::vector<Aggregate> aggregate(const OJson& results);

// One row per run: run, point, repeat, the sweep keys, status, the metrics, device, driver...
std::string resultsCsv(const OJson& results);
std::string summaryMarkdown(const Experiment& e, const OJson& results);

// Writes NAME.gp (a gnuplot script) and draws NAME.png for each plot of the experiment, each
// atomically. Returns the PNGs drawn; a plot without a drawable point, or no gnuplot on the
// PATH, gives a warning (in `warnings`) and no PNG.
std::vector<std::string> drawPlots(const Experiment& e, const OJson& results, const std::string& outDir,
                                   std::vector<std::string>& warnings);

}  // namespace rad::bench
