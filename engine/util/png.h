// PNG encoding/decoding shared by the analyses (patch map) and the renderer (frames).
// Uses Debian's libstb (stb_image_write / stb_image; the implementation lives in libstb).
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace spreadlab {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;                  // 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA
  std::vector<unsigned char> pixels;  // row-major, top row first, width*height*channels bytes
};

// Encodes pixels (row-major, top row first) as PNG bytes. Throws std::runtime_error on failure.
std::string encode_png(const unsigned char* pixels, int width, int height, int channels);
inline std::string encode_png(const Image& img) {
  return encode_png(img.pixels.data(), img.width, img.height, img.channels);
}

// Encodes and writes atomically (write_file_atomic).
void write_png_atomic(const std::string& path, const Image& img);

// Decodes PNG (or any format stb_image reads). Throws InputError naming `name` on failure.
Image decode_png(std::string_view bytes, const std::string& name = "png data");
// Reads and decodes a file. Throws InputError naming the path.
Image read_png(const std::string& path);

}  // namespace spreadlab
