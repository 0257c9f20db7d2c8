// LocalScheduler: each task's commands as child processes of this machine, N tasks at a time.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <thread>

#include "engine/batch/scheduler.h"

extern char** environ;

namespace spreadlab::batch {

namespace fs = std::filesystem;

std::string self_exe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("spreadlab") : p.string();
}

std::string shell_quote(const std::string& s) {
  std::string r = "'";
  for (char c : s) {
    if (c == '\'')
      r += "'\\''";
    else
      r.push_back(c);
  }
  return r + "'";
}

std::string last_line(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return "";
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  const std::streamoff from = size > 4096 ? size - 4096 : 0;
  f.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  for (char& c : tail)
    if (c == '\r') c = '\n';
  while (!tail.empty() && (tail.back() == '\n' || tail.back() == ' ')) tail.pop_back();
  const size_t nl = tail.rfind('\n');
  return nl == std::string::npos ? tail : tail.substr(nl + 1);
}

namespace {

// Starts argv with stdout and stderr to `log` (appended or truncated), stdin from /dev/null.
pid_t spawn(const std::vector<std::string>& args, const std::string& log, bool append) {
  if (args.empty()) throw std::runtime_error("scheduler: a task with an empty command");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("scheduler: cannot start " + args[0] + ": " + std::strerror(rc));
  return pid;
}

struct Slot {
  size_t task = 0, command = 0;
  std::chrono::steady_clock::time_point started;
};

}  // namespace

bool LocalScheduler::run(const std::vector<Task>& tasks, const Events& ev) {
  std::map<pid_t, Slot> running;
  size_t next = 0, ended = 0;
  bool terminated = false;
  auto start_command = [&](Slot s) {
    const Task& t = tasks[s.task];
    std::vector<std::string> args = t.commands[s.command];
    if (s.command == 0 && !t.resume_if_exists.empty() && fs::exists(t.resume_if_exists)) args.push_back("--resume");
    const pid_t pid = spawn(args, t.log, s.command > 0 || t.append_log);
    running[pid] = s;
    if (ev.started) ev.started(s.task, s.command);
  };
  while (next < tasks.size() || !running.empty()) {
    const int stop = ev.stop ? ev.stop() : 0;
    if (stop >= 2 && !terminated) {
      terminated = true;
      for (auto& [pid, s] : running) ::kill(pid, SIGTERM);
    }
    while (stop == 0 && next < tasks.size() && running.size() < static_cast<size_t>(jobs_)) {
      Slot s{next++, 0, std::chrono::steady_clock::now()};
      if (tasks[s.task].commands.empty()) {
        ++ended;
        if (ev.finished) ev.finished(s.task, TaskResult{});
        continue;
      }
      start_command(s);
    }
    if (stop > 0 && running.empty()) break;
    bool reaped = false;
    for (auto it = running.begin(); it != running.end();) {
      int status = 0;
      const pid_t r = ::waitpid(it->first, &status, WNOHANG);
      if (r == 0 || (r < 0 && errno == EINTR)) {
        ++it;
        continue;
      }
      reaped = true;
      const Slot s = it->second;
      it = running.erase(it);
      const int code = r < 0 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (code == 0 && s.command + 1 < tasks[s.task].commands.size() && !terminated) {
        start_command(Slot{s.task, s.command + 1, s.started});
        continue;
      }
      TaskResult res;
      res.code = code;
      res.failed_command = code == 0 ? 0 : s.command;
      res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.started).count();
      ++ended;
      if (ev.finished) ev.finished(s.task, res);
    }
    if (!reaped) {
      if (ev.tick) ev.tick();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  return ended == tasks.size();
}

}  // namespace spreadlab::batch
