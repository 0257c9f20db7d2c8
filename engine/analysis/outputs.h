// A set of output files built in memory, written only when everything has been computed (so
// bad input leaves no partial output); each file is written atomically.
#pragma once
#include <string>
#include <vector>

namespace spreadlab::analysis {

struct OutputFile {
  std::string name;   // relative to the output folder
  std::string bytes;
};

struct OutputSet {
  std::vector<OutputFile> files;
  std::vector<std::string> warnings;  // one line each, printed by the command
  void add(std::string name, std::string bytes) { files.push_back({std::move(name), std::move(bytes)}); }
  // Creates dir and writes every file atomically; returns the paths written.
  std::vector<std::string> write(const std::string& dir) const;
};

}  // namespace spreadlab::analysis
