#include "render/ffmpeg_pipe.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

extern char** environ;

namespace spreadlab::render {

FfmpegPipe::FfmpegPipe(const std::string& path, int width, int height, double fps, const FfmpegOptions& opt)
    : path_(path), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || !(fps > 0.0)) throw std::invalid_argument("FfmpegPipe: bad size or frame rate");
  tmp_path_ = path + ".tmp." + std::to_string(::getpid()) + ".mp4";
  char log_template[] = "/tmp/spreadlab-ffmpeg-XXXXXX";
  const int log_fd = ::mkstemp(log_template);
  if (log_fd < 0) throw std::runtime_error(std::string("FfmpegPipe: cannot create a log file: ") + std::strerror(errno));
  log_path_ = log_template;

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    ::close(log_fd);
    throw std::runtime_error(std::string("FfmpegPipe: pipe failed: ") + std::strerror(errno));
  }
  char size[64], rate[64];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  // yuv420p needs even sizes: pad by one pixel where needed.
  std::string vf = std::string(opt.vflip ? "vflip," : "") + "pad=ceil(iw/2)*2:ceil(ih/2)*2";
  const std::string crf = std::to_string(opt.crf);
  std::vector<std::string> args = {opt.ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgba", "-s", size, "-r", rate, "-i", "-",
                                   "-vf", vf, "-c:v", "libx264", "-preset", opt.preset, "-crf", crf,
                                   "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4", tmp_path_};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, log_fd, 2);
  // -nostdin is about interaction; stdin still carries the frames ("-i -").
  const int rc = ::posix_spawnp(&pid_, opt.ffmpeg.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[0]);
  ::close(log_fd);
  if (rc != 0) {
    ::close(fds[1]);
    ::unlink(log_path_.c_str());
    pid_ = -1;
    throw std::runtime_error("cannot start " + opt.ffmpeg + ": " + std::strerror(rc) +
                             " (install ffmpeg to write movies)");
  }
  fd_ = fds[1];
}

FfmpegPipe::~FfmpegPipe() {
  try {
    close();
  } catch (...) {
  }
}

std::string FfmpegPipe::error_tail() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > 2000) s = "..." + s.substr(s.size() - 2000);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s.empty() ? "(no message)" : s;
}

void FfmpegPipe::abort_child() {
  if (fd_ >= 0) ::close(fd_), fd_ = -1;
  if (pid_ > 0) {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  ::unlink(tmp_path_.c_str());
}

void FfmpegPipe::write_frame(const uint8_t* rgba) {
  if (closed_ || fd_ < 0) throw std::runtime_error("FfmpegPipe::write_frame after close (" + path_ + ")");
  // A dead ffmpeg turns writes into EPIPE; keep SIGPIPE from killing the process meanwhile.
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  const size_t total = size_t(width_) * size_t(height_) * 4;
  size_t done = 0;
  int err = 0;
  while (done < total) {
    const ssize_t n = ::write(fd_, rgba + done, total - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    done += size_t(n);
  }
  if (err == EPIPE) {  // discard the pending SIGPIPE before unblocking
    const timespec zero{0, 0};
    sigtimedwait(&block, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (err) {
    abort_child();
    closed_ = true;
    const std::string tail = error_tail();
    ::unlink(log_path_.c_str());
    throw std::runtime_error("ffmpeg stopped while writing " + path_ + " (frame " + std::to_string(frames_) +
                             ", " + std::strerror(err) + "): " + tail);
  }
  ++frames_;
}

void FfmpegPipe::close() {
  if (closed_) return;
  closed_ = true;
  if (fd_ >= 0) ::close(fd_), fd_ = -1;
  int status = 0;
  pid_t r;
  do r = ::waitpid(pid_, &status, 0);
  while (r < 0 && errno == EINTR);
  pid_ = -1;
  const bool ok = r > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!ok) {
    const std::string tail = error_tail();
    ::unlink(log_path_.c_str());
    ::unlink(tmp_path_.c_str());
    throw std::runtime_error("ffmpeg failed writing " + path_ + " (" +
                             (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                                : std::string("killed")) + "): " + tail);
  }
  ::unlink(log_path_.c_str());
  if (frames_ == 0) {
    ::unlink(tmp_path_.c_str());
    throw std::runtime_error("FfmpegPipe: no frames written to " + path_);
  }
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp_path_.c_str());
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(e));
  }
}

}  // namespace spreadlab::render
