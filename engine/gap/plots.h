// The diagnosis's figures as PNG bytes: gnuplot (subprocess, pngcairo or png) when it runs,
// else a plain image drawn with engine/util/png.h (cells only, no text; report.md lists rows
// and columns).
#pragma once
#include <string>
#include <vector>

namespace spreadlab::gap {

// Observable x condition, coloured by z (blue -5 .. white 0 .. red +5; grey = no value).
std::string gap_map_png(const std::vector<std::string>& rows, const std::vector<std::string>& cols,
                        const std::vector<std::vector<double>>& z, const std::string& title);
// One bar per name.
std::string bar_chart_png(const std::vector<std::string>& names, const std::vector<double>& values,
                          const std::string& title);

}  // namespace spreadlab::gap
