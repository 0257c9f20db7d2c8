// PNG files for the renderer (stb_image_write / stb_image from Debian's libstb). The render
// library keeps its own writer so it does not depend on the engine.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace spreadlab::render {

// Writes an RGBA image, rows top to bottom, atomically (temporary file + rename). Throws
// std::runtime_error naming the path on failure.
void write_png(const std::string& path, int width, int height, const uint8_t* rgba_top_down);
// Reads a PNG as RGBA, rows top to bottom. Throws std::runtime_error naming the path.
std::vector<uint8_t> read_png(const std::string& path, int& width, int& height);
// Flips an RGBA image vertically in place (GL's bottom-up rows <-> top-down).
void flip_rows(uint8_t* rgba, int width, int height);

}  // namespace spreadlab::render
