#include "output/gnuplot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "base/error.h"

namespace rad {

const Gnuplot& gnuplot() {
  static const Gnuplot g = [] {
    Gnuplot r;
    r.available = std::system("gnuplot --version >/dev/null 2>&1") == 0;
    r.cairo = r.available && std::system("gnuplot -e 'set terminal pngcairo' >/dev/null 2>&1") == 0;
    return r;
  }();
  return g;
}

std::string gnuplotQuote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' || c == '\\' ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}

std::string gnuplotTerminal(bool cairo, int width, int height) {
  const std::string size = " size " + std::to_string(width) + "," + std::to_string(height);
  return cairo ? "set terminal pngcairo" + size + " font \"DejaVu Sans,10\" noenhanced\n"
               : "set terminal png" + size + " noenhanced\n";
}

bool runGnuplot(const std::string& program, AtomicFile& png) {
  if (!gnuplot().available) return false;
  std::FILE* pipe = ::popen("gnuplot", "w");
  if (!pipe) throw RuntimeError("cannot start gnuplot");
  std::fprintf(pipe, "outfile = %s\n", gnuplotQuote(png.tmpPath()).c_str());
  std::fwrite(program.data(), 1, program.size(), pipe);
  const int status = ::pclose(pipe);
  if (status != 0 || !std::filesystem::exists(png.tmpPath())) return false;
  png.commit();
  return true;
}

bool drawConvergencePlot(AtomicFile& png, const std::vector<double>& seconds, const std::vector<double>& unshot,
                         double tolerance, const std::string& title) {
  std::ostringstream g;
  g.precision(9);
  g << gnuplotTerminal(gnuplot().cairo, 900, 420) << "set output outfile\n";
  // At most ~2000 points per curve: a long bake's every shot would only slow gnuplot down.
  const size_t n = std::min(seconds.size(), unshot.size()), stride = std::max<size_t>(1, n / 2000);
  g << "$d << EOD\n";
  for (size_t i = 0; i < n; i += stride)
    if (unshot[i] > 0 && std::isfinite(unshot[i])) g << i + 1 << " " << seconds[i] << " " << unshot[i] << "\n";
  if (n > 0 && (n - 1) % stride != 0 && unshot[n - 1] > 0) g << n << " " << seconds[n - 1] << " " << unshot[n - 1] << "\n";
  g << "EOD\n";
  g << "set multiplot layout 1,2 title " << gnuplotQuote(title) << "\n";
  g << "set logscale y 10\nset format y \"%.0e\"\nset grid\nset key top right\nset ylabel \"unshot fraction\"\n";
  char tolText[32];
  std::snprintf(tolText, sizeof tolText, "%g", tolerance);
  const std::string tol = tolText;
  const std::string curves = " with lines lw 2 lc rgb \"#1f77b4\" title \"unshot / emitted\", " + tol +
                             " with lines dt 2 lw 2 lc rgb \"#d62728\" title \"tolerance " + tol + "\"\n";
  g << "set xlabel \"seconds (solve)\"\nplot $d using 2:3" << curves;
  g << "set xlabel \"shots\"\nplot $d using 1:3" << curves;
  g << "unset multiplot\n";
  return runGnuplot(g.str(), png);
}

}  // namespace rad
