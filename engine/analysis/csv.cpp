#include "engine/analysis/csv.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/util/errors.h"
#include "engine/util/printable.h"

namespace spreadlab::analysis {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> cells;
  size_t start = 0;
  while (true) {
    size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                              : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string join(const std::vector<std::string_view>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) s.push_back(',');
    s.append(v[i]);
  }
  return s;
}

}  // namespace

CsvTable parse_csv(std::string_view text, const std::string& name, const CsvSpec& spec) {
  CsvTable t;
  t.name = name;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  int lineno = 0;
  size_t pos = 0;
  bool have_header = false;
  int header_line = 0;
  std::vector<std::string_view> header;
  std::vector<std::pair<std::string, size_t>> wanted;  // column name, cell index
  while (pos <= text.size()) {
    size_t nl = text.find('\n', pos);
    std::string_view raw = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = (nl == std::string_view::npos) ? text.size() + 1 : nl + 1;
    ++lineno;
    std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    std::vector<std::string_view> cells = split(line);
    if (!have_header) {
      have_header = true;
      header_line = lineno;
      header = cells;
      std::vector<std::string> missing;
      for (const auto& col : spec.required) {
        size_t idx = header.size();
        for (size_t i = 0; i < header.size(); ++i)
          if (header[i] == col) { idx = i; break; }
        if (idx == header.size()) missing.push_back(col);
        else wanted.emplace_back(col, idx);
      }
      if (!missing.empty()) {
        std::string m;
        for (size_t i = 0; i < missing.size(); ++i) {
          if (i) m.append(", ");
          m.append(missing[i]);
        }
        throw InputError(name + ":" + std::to_string(lineno) + ": missing column" +
                         (missing.size() > 1 ? "s " : " ") + m + " (header is '" + printable(join(header)) +
                         "')");
      }
      for (const auto& col : spec.optional)
        for (size_t i = 0; i < header.size(); ++i)
          if (header[i] == col) { wanted.emplace_back(col, i); break; }
      for (const auto& [col, idx] : wanted) t.columns[col];
      continue;
    }
    if (cells.size() != header.size())
      throw InputError(name + ":" + std::to_string(lineno) + ": " + std::to_string(cells.size()) +
                       " cells, the header has " + std::to_string(header.size()));
    for (const auto& [col, idx] : wanted) {
      std::string_view cell = cells[idx];
      double v = 0.0;
      const char* b = cell.data();
      const char* e = cell.data() + cell.size();
      if (!cell.empty() && *b == '+') ++b;
      auto [ptr, ec] = std::from_chars(b, e, v);
      std::string where = name + ":" + std::to_string(lineno) + ": column " +
                          std::to_string(idx + 1) + " (" + col + "): ";
      if (cell.empty()) throw InputError(where + "empty cell");
      if (ec != std::errc() || ptr != e)
        throw InputError(where + "'" + printable(cell) + "' is not a number");
      if (!std::isfinite(v))
        throw InputError(where + "'" + printable(cell) + "' is not finite (NaN or inf)");
      t.columns[col].push_back(v);
    }
    t.line.push_back(lineno);
  }
  if (!have_header) throw InputError(name + ": empty file (no header line)");
  if (t.rows() == 0 && !spec.allow_no_rows)
    throw InputError(name + ":" + std::to_string(header_line) + ": no data rows after the header");
  return t;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return ss.str();
}

CsvTable read_csv_file(const std::string& path, const CsvSpec& spec) {
  return parse_csv(read_text_file(path), path, spec);
}

}  // namespace spreadlab::analysis
