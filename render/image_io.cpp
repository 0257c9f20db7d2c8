#include "render/image_io.h"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace spreadlab::render {

void write_png(const std::string& path, int width, int height, const uint8_t* rgba) {
  if (width <= 0 || height <= 0 || !rgba) throw std::runtime_error("write_png " + path + ": empty image");
  std::vector<unsigned char> png;
  auto sink = [](void* ctx, void* data, int size) {
    auto* out = static_cast<std::vector<unsigned char>*>(ctx);
    out->insert(out->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
  };
  if (!stbi_write_png_to_func(sink, &png, width, height, 4, rgba, width * 4) || png.empty())
    throw std::runtime_error("write_png " + path + ": PNG encoding failed");
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  }
  const bool ok = std::fwrite(png.data(), 1, png.size(), f) == png.size() && std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  const int err = errno;
  std::fclose(f);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(ok ? errno : err));
  }
}

std::vector<uint8_t> read_png(const std::string& path, int& width, int& height) {
  int n = 0;
  unsigned char* data = stbi_load(path.c_str(), &width, &height, &n, 4);
  if (!data) throw std::runtime_error("cannot read PNG " + path + ": " + stbi_failure_reason());
  std::vector<uint8_t> out(data, data + size_t(width) * size_t(height) * 4);
  stbi_image_free(data);
  return out;
}

void flip_rows(uint8_t* rgba, int width, int height) {
  const size_t row = size_t(width) * 4;
  for (int y = 0; y < height / 2; ++y)
    std::swap_ranges(rgba + size_t(y) * row, rgba + size_t(y + 1) * row, rgba + size_t(height - 1 - y) * row);
}

}  // namespace spreadlab::render
