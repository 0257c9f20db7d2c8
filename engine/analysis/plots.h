// PNG figures drawn by Debian's gnuplot, run as a subprocess on a script holding the data
// (datablocks) in a private temporary folder; the PNG bytes are returned, so the caller writes
// them atomically with the rest. Terminal: pngcairo when gnuplot has it, else png.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace spreadlab::analysis {

struct PlotSeries {
  std::string title;                 // legend entry ("" = none)
  std::vector<double> x, y;
  std::string style = "linespoints";  // gnuplot "with" clause: points, lines, boxes, impulses...
};

struct PlotFunction {  // a fitted curve: gnuplot expression in x, e.g. "2.0*(x-1.0)"
  std::string title, expr;
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  std::vector<PlotFunction> functions;
  bool logy = false;
  std::optional<std::pair<double, double>> xrange, yrange;
  std::vector<std::string> extra;   // raw gnuplot commands before `plot` (e.g. arrows)
  int width = 900, height = 600;
};

// True when `gnuplot` can be run.
bool gnuplot_available();

// The PNG bytes, or nullopt with *error set (gnuplot missing or failing). Series with no
// points are left out (and for logy, points with y <= 0); with no data at all the plot says so.
std::optional<std::string> render_plot(const PlotSpec& spec, std::string* error = nullptr);

// The gnuplot script for spec writing to png_path (exposed for tests and debugging).
std::string gnuplot_script(const PlotSpec& spec, const std::string& png_path, const std::string& terminal);

}  // namespace spreadlab::analysis
