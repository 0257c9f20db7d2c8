// Numeric CSV reading for the analyses. One header line naming the columns, then one row per
// line; cells separated by ',', surrounding spaces ignored; blank lines and lines starting with
// '#' skipped; a UTF-8 BOM and CRLF line ends accepted. Only the requested columns are parsed
// (others may hold anything), each cell must be a finite number.
// Every error is an InputError with one line "FILE:LINE: what is wrong" (column named).
#pragma once
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace spreadlab::analysis {

struct CsvTable {
  std::string name;                                   // the file name used in messages
  std::map<std::string, std::vector<double>> columns;  // requested columns that are present
  std::vector<int> line;                              // file line (1-based) of each row

  size_t rows() const { return line.size(); }
  bool has(const std::string& col) const { return columns.count(col) != 0; }
  const std::vector<double>& col(const std::string& c) const { return columns.at(c); }
  // "FILE:LINE" of a row, for messages of later checks.
  std::string where(size_t row) const { return name + ":" + std::to_string(line.at(row)); }
};

struct CsvSpec {
  std::vector<std::string> required;  // missing -> error naming them and the header found
  std::vector<std::string> optional;  // parsed when present
  bool allow_no_rows = false;         // header only: error unless allowed
};

// Parses text (name is used in messages).
CsvTable parse_csv(std::string_view text, const std::string& name, const CsvSpec& spec);
// Reads a file; a missing or unreadable file is an InputError naming it.
CsvTable read_csv_file(const std::string& path, const CsvSpec& spec);

// Reads a whole file into a string; InputError naming the path when it cannot.
std::string read_text_file(const std::string& path);

}  // namespace spreadlab::analysis
