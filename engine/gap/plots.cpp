#include "engine/gap/plots.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/analysis/csv.h"
#include "engine/util/png.h"

namespace spreadlab::gap {

namespace {
namespace fs = std::filesystem;

std::string quote(std::string s) {
  std::string o;
  for (char c : s) o += (c == '"' || c == '\\') ? '_' : c;
  return "\"" + o + "\"";
}

// Runs the script (which writes OUT.png in its folder); returns the PNG bytes or "".
std::string gnuplot(const std::string& body) {
  char tmpl[] = "/tmp/spreadlab-gap-plot-XXXXXX";
  if (!mkdtemp(tmpl)) return "";
  const std::string dir = tmpl;
  std::string png;
  for (const char* term : {"pngcairo", "png"}) {
    {
      std::ofstream f(dir + "/plot.gp");
      f << "set terminal " << term << " size 1000,700\nset output '" << dir << "/out.png'\n" << body;
    }
    const std::string cmd = "gnuplot '" + dir + "/plot.gp' > '" + dir + "/log' 2>&1";
    if (std::system(cmd.c_str()) == 0 && fs::exists(dir + "/out.png") && fs::file_size(dir + "/out.png") > 0) {
      png = analysis::read_text_file(dir + "/out.png");
      break;
    }
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return png;
}

void colour(double z, unsigned char* p) {
  if (!std::isfinite(z)) {
    p[0] = p[1] = p[2] = 160;
    return;
  }
  const double t = std::clamp(z / 5.0, -1.0, 1.0);
  if (t >= 0) {
    p[0] = 255;
    p[1] = p[2] = static_cast<unsigned char>(255 * (1 - t));
  } else {
    p[2] = 255;
    p[0] = p[1] = static_cast<unsigned char>(255 * (1 + t));
  }
}
}  // namespace

std::string gap_map_png(const std::vector<std::string>& rows, const std::vector<std::string>& cols,
                        const std::vector<std::vector<double>>& z, const std::string& title) {
  std::ostringstream s;
  s << "set title " << quote(title) << "\nset palette defined (-5 'blue', 0 'white', 5 'red')\nset cbrange [-5:5]\n"
    << "set cblabel 'z'\nset xrange [-0.5:" << cols.size() - 0.5 << "]\nset yrange [-0.5:" << rows.size() - 0.5
    << "]\nset lmargin 30\nset bmargin 6\nset xtics rotate by -30\nset xtics (";
  for (size_t c = 0; c < cols.size(); ++c) s << (c ? "," : "") << quote(cols[c]) << " " << c;
  s << ")\nset ytics (";
  for (size_t r = 0; r < rows.size(); ++r) s << (r ? "," : "") << quote(rows[r]) << " " << r;
  s << ")\n$d << EOD\n";
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < cols.size(); ++c) {
      const double v = z[r][c];
      s << c << " " << r << " " << (std::isfinite(v) ? std::clamp(v, -5.0, 5.0) : 0.0) << "\n";
    }
  s << "EOD\n$t << EOD\n";
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < cols.size(); ++c)
      if (std::isfinite(z[r][c])) s << c << " " << r << " " << std::round(z[r][c] * 10) / 10 << "\n";
  s << "EOD\nplot $d using 1:2:3 with image notitle, $t using 1:2:(sprintf('%.1f',$3)) with labels notitle\n";
  std::string png = gnuplot(s.str());
  if (!png.empty()) return png;
  const int cw = 60, ch = 24;
  Image img;
  img.width = std::max<int>(1, static_cast<int>(cols.size()) * cw);
  img.height = std::max<int>(1, static_cast<int>(rows.size()) * ch);
  img.channels = 3;
  img.pixels.assign(static_cast<size_t>(img.width) * img.height * 3, 255);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const size_t r = y / ch, c = x / cw;
      unsigned char* p = &img.pixels[(static_cast<size_t>(y) * img.width + x) * 3];
      if (x % cw == 0 || y % ch == 0) p[0] = p[1] = p[2] = 0;
      else colour(r < z.size() && c < z[r].size() ? z[r][c] : NAN, p);
    }
  return encode_png(img);
}

std::string bar_chart_png(const std::vector<std::string>& names, const std::vector<double>& values,
                          const std::string& title) {
  std::ostringstream s;
  s << "set title " << quote(title) << "\nset style fill solid 0.6\nset boxwidth 0.7\nset yrange [0:*]\n"
    << "set xtics rotate by -30\nset bmargin 6\nset ylabel 'chi^2'\nset xtics (";
  for (size_t k = 0; k < names.size(); ++k) s << (k ? "," : "") << quote(names[k]) << " " << k;
  s << ")\n$d << EOD\n";
  for (size_t k = 0; k < values.size(); ++k) s << k << " " << values[k] << "\n";
  s << "EOD\nplot $d using 1:2 with boxes notitle\n";
  std::string png = gnuplot(s.str());
  if (!png.empty()) return png;
  const int bw = 40, H = 200;
  double vmax = 0;
  for (double v : values) vmax = std::max(vmax, std::isfinite(v) ? v : 0.0);
  Image img;
  img.width = std::max<int>(1, static_cast<int>(values.size()) * bw);
  img.height = H;
  img.channels = 3;
  img.pixels.assign(static_cast<size_t>(img.width) * H * 3, 255);
  for (size_t k = 0; k < values.size(); ++k) {
    const int h = vmax > 0 ? static_cast<int>(H * values[k] / vmax) : 0;
    for (int y = H - h; y < H; ++y)
      for (int x = static_cast<int>(k) * bw + 5; x < static_cast<int>(k + 1) * bw - 5; ++x) {
        unsigned char* p = &img.pixels[(static_cast<size_t>(y) * img.width + x) * 3];
        p[0] = 70; p[1] = 110; p[2] = 180;
      }
  }
  return encode_png(img);
}

}  // namespace spreadlab::gap
