#include "engine/util/png.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

namespace spreadlab {
namespace {
void append_bytes(void* ctx, void* data, int size) {
  static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), static_cast<size_t>(size));
}
}  // namespace

std::string encode_png(const unsigned char* pixels, int width, int height, int channels) {
  if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || pixels == nullptr)
    throw std::runtime_error("encode_png: bad image size " + std::to_string(width) + "x" +
                             std::to_string(height) + "x" + std::to_string(channels));
  std::string out;
  if (stbi_write_png_to_func(&append_bytes, &out, width, height, channels, pixels,
                             width * channels) == 0 ||
      out.empty())
    throw std::runtime_error("encode_png: stb_image_write failed");
  return out;
}

void write_png_atomic(const std::string& path, const Image& img) {
  write_file_atomic(path, encode_png(img));
}

Image decode_png(std::string_view bytes, const std::string& name) {
  int w = 0, h = 0, c = 0;
  unsigned char* data =
      stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                            static_cast<int>(bytes.size()), &w, &h, &c, 0);
  if (data == nullptr)
    throw InputError(name + ": not a readable image: " +
                     (stbi_failure_reason() ? stbi_failure_reason() : "unknown"));
  Image img;
  img.width = w;
  img.height = h;
  img.channels = c;
  img.pixels.assign(data, data + static_cast<size_t>(w) * h * c);
  stbi_image_free(data);
  return img;
}

Image read_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return decode_png(ss.str(), path);
}

}  // namespace spreadlab
