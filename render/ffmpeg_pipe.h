// Movies through the real ffmpeg (libx264): raw RGBA frames are piped to
//   ffmpeg -f rawvideo -pix_fmt rgba -s WxH -r FPS -i - -vf vflip -c:v libx264 -pix_fmt yuv420p
// (no PNG round trip). Frames are in GL order (bottom row first, HeadlessRenderer::read_rgba_gl);
// ffmpeg flips them. The movie is written to a temporary name and renamed on a clean close,
// so a failed or killed run leaves no half-written movie under the final name.
#pragma once
#include <sys/types.h>

#include <cstdint>
#include <string>

namespace spreadlab::render {

struct FfmpegOptions {
  std::string ffmpeg = "ffmpeg";  // executable (searched in PATH)
  int crf = 20;                   // x264 quality (lower = better)
  std::string preset = "veryfast";
  bool vflip = true;              // frames are bottom-up (GL order)
};

class FfmpegPipe {
 public:
  // Starts ffmpeg writing `path` (.mp4). Throws std::runtime_error if it cannot start.
  FfmpegPipe(const std::string& path, int width, int height, double fps, const FfmpegOptions& opt = {});
  ~FfmpegPipe();  // closes; errors are swallowed (call close() to see them)
  FfmpegPipe(const FfmpegPipe&) = delete;
  FfmpegPipe& operator=(const FfmpegPipe&) = delete;

  // One frame, width*height*4 bytes RGBA. Throws if ffmpeg died (with its last messages).
  void write_frame(const uint8_t* rgba);
  // Ends the stream, waits for ffmpeg; throws if it failed. Idempotent.
  void close();

  int frames_written() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  std::string error_tail() const;
  void abort_child();
  std::string path_, tmp_path_, log_path_;
  int width_, height_;
  int fd_ = -1;
  pid_t pid_ = -1;
  int frames_ = 0;
  bool closed_ = false;
};

}  // namespace spreadlab::render
