// Atomic file output: write to "<path>.tmp.<pid>", flush, fsync, rename over <path>.
// A killed run never leaves a half-written file; write errors (full disk) throw.
#pragma once
#include <string>
#include <string_view>

namespace spreadlab {

// Writes the whole content atomically. Throws std::runtime_error naming the path on failure.
void write_file_atomic(const std::string& path, std::string_view content);

// Creates a directory and its parents; throws InputError naming the path if it cannot.
void make_dirs(const std::string& path);

}  // namespace spreadlab
