// Plots drawn by gnuplot (a Debian package, gnuplot-nox), shared by `radiosity bench`'s sweep
// plots and the bake's convergence.png: one way to find gnuplot, pick its PNG terminal and run
// a script into an AtomicFile.
#pragma once
#include <string>
#include <vector>

#include "output/output.h"

namespace rad {

struct Gnuplot {
  bool available = false;  // `gnuplot` on the PATH
  bool cairo = false;      // its pngcairo terminal (antialiased) works
};
// Probed once per process.
const Gnuplot& gnuplot();

// A gnuplot double-quoted string.
std::string gnuplotQuote(const std::string& s);
// "set terminal ..." for a PNG of width x height pixels: pngcairo when `cairo`, else png.
std::string gnuplotTerminal(bool cairo, int width, int height);

// Runs gnuplot on `program` with the variable `outfile` set to png's temporary path first, and
// commits png when gnuplot succeeded and wrote it. Returns false (nothing committed) when gnuplot
// is missing or failed. Throws RuntimeError only when it cannot be started.
bool runGnuplot(const std::string& program, AtomicFile& png);

// The bake's convergence.png: unshot fraction (log scale) against seconds and against shots,
// the tolerance marked. `seconds` and `unshot` are per shot. Returns false as runGnuplot.
bool drawConvergencePlot(AtomicFile& png, const std::vector<double>& seconds, const std::vector<double>& unshot,
                         double tolerance, const std::string& title);

}  // namespace rad
