// SIGINT/SIGTERM as a stop request: while a StopSignals object lives, the two signals set a flag
// (the long loop checks it, writes a checkpoint and stops cleanly) instead of killing the
// process; the previous handlers come back when it is destroyed. Shared by `run` and `sweep`.
#pragma once
#include <atomic>
#include <csignal>

namespace spreadlab {

class StopSignals {
 public:
  StopSignals() {
    flag().store(0);
    old_int_ = std::signal(SIGINT, &StopSignals::on_signal);
    old_term_ = std::signal(SIGTERM, &StopSignals::on_signal);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  static bool requested() { return flag().load() != 0; }

 private:
  static std::atomic<int>& flag() {
    static std::atomic<int> f{0};
    return f;
  }
  static void on_signal(int sig) { flag().store(sig); }
  using Handler = void (*)(int);
  Handler old_int_, old_term_;
};

}  // namespace spreadlab
