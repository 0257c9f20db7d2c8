#include "engine/analysis/plots.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace spreadlab::analysis {
namespace {

std::string quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (c == '\n') { q += "\\n"; continue; }
    q += c;
  }
  return q + "\"";
}

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}

// Runs gnuplot on script in dir; returns exit status (-1 when it cannot start).
int run_gnuplot(const std::string& dir, const std::string& script_path) {
  const std::string log = dir + "/gnuplot.log";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::string prog = "gnuplot";
  char* argv[] = {prog.data(), const_cast<char*>(script_path.c_str()), nullptr};
  pid_t pid = 0;
  int rc = posix_spawnp(&pid, "gnuplot", &fa, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct TempDir {
  std::string path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "spreadlab-plot-XXXXXX").string();
    if (mkdtemp(tmpl.data())) path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
};

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string& terminal() {
  static const std::string t = [] {
    TempDir d;
    if (d.path.empty()) return std::string("png");
    const std::string s = d.path + "/probe.gp";
    std::ofstream(s) << "set terminal pngcairo\n";
    return std::string(run_gnuplot(d.path, s) == 0 ? "pngcairo" : "png");
  }();
  return t;
}

}  // namespace

bool gnuplot_available() {
  TempDir d;
  if (d.path.empty()) return false;
  const std::string s = d.path + "/probe.gp";
  std::ofstream(s) << "print 1\n";
  return run_gnuplot(d.path, s) == 0;
}

std::string gnuplot_script(const PlotSpec& spec, const std::string& png_path, const std::string& term) {
  std::ostringstream o;
  o << "set encoding utf8\n";
  if (term == "pngcairo")
    o << "set terminal pngcairo size " << spec.width << "," << spec.height << " enhanced font 'DejaVu Sans,12'\n";
  else
    o << "set terminal png size " << spec.width << "," << spec.height << "\n";
  o << "set output " << quote(png_path) << "\n";
  o << "set title " << quote(spec.title) << "\n";
  o << "set xlabel " << quote(spec.xlabel) << "\n";
  o << "set ylabel " << quote(spec.ylabel) << "\n";
  o << "set grid\nset key inside right top box opaque\nset border lw 1.2\n";
  if (spec.logy) o << "set logscale y\n";
  if (spec.xrange) o << "set xrange [" << num(spec.xrange->first) << ":" << num(spec.xrange->second) << "]\n";
  if (spec.yrange) o << "set yrange [" << num(spec.yrange->first) << ":" << num(spec.yrange->second) << "]\n";
  for (const auto& e : spec.extra) o << e << "\n";
  std::vector<std::string> items;
  int n = 0;
  for (const auto& s : spec.series) {
    std::ostringstream d;
    int pts = 0;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      if (spec.logy && !(s.y[i] > 0)) continue;
      d << num(s.x[i]) << " " << num(s.y[i]) << "\n";
      ++pts;
    }
    if (pts == 0) continue;
    const std::string block = "$d" + std::to_string(n++);
    o << block << " << EOD\n" << d.str() << "EOD\n";
    items.push_back(block + " using 1:2 with " + s.style +
                    (s.style.find("lw") == std::string::npos ? " lw 2 " : " ") +
                    (s.title.empty() ? std::string("notitle") : "title " + quote(s.title)));
  }
  for (const auto& f : spec.functions)
    items.push_back(f.expr + " with lines lw 2 dt 2 " +
                    (f.title.empty() ? std::string("notitle") : "title " + quote(f.title)));
  if (n == 0) {
    o << "set label 1 \"no data\" at graph 0.5, graph 0.5 center font ',20'\n";
    if (!spec.xrange) o << "set xrange [0:1]\n";
    if (!spec.yrange) o << "set yrange [" << (spec.logy ? "0.1:10" : "0:1") << "]\n";
    o << "plot NaN notitle\n";
    return o.str();
  }
  o << "plot ";
  for (size_t i = 0; i < items.size(); ++i) o << (i ? ", \\\n     " : "") << items[i];
  o << "\n";
  return o.str();
}

std::optional<std::string> render_plot(const PlotSpec& spec, std::string* error) {
  TempDir d;
  if (d.path.empty()) {
    if (error) *error = "cannot create a temporary folder for gnuplot";
    return std::nullopt;
  }
  const std::string png = d.path + "/plot.png", script = d.path + "/plot.gp";
  {
    std::ofstream s(script);
    s << gnuplot_script(spec, png, terminal());
    if (!s) {
      if (error) *error = "cannot write the gnuplot script";
      return std::nullopt;
    }
  }
  const int rc = run_gnuplot(d.path, script);
  if (rc != 0) {
    if (error) {
      std::string log = slurp(d.path + "/gnuplot.log");
      if (log.size() > 300) log = log.substr(log.size() - 300);
      for (char& c : log) if (c == '\n') c = ' ';
      *error = rc < 0 ? "gnuplot not found (install gnuplot-nox)" : "gnuplot failed: " + log;
    }
    return std::nullopt;
  }
  std::string bytes = slurp(png);
  if (bytes.size() < 8) {
    if (error) *error = "gnuplot wrote no image";
    return std::nullopt;
  }
  return bytes;
}

}  // namespace spreadlab::analysis
