#include "render/engine_view/jam_clips.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "engine/util/atomic_file.h"
#include "render/ffmpeg_pipe.h"

namespace spreadlab::render {

void OnlineJamDetector::update(double t_begin, double file_window, const std::vector<double>& mass, double min_s,
                               const std::function<void(const OnlineJam&)>& on_long,
                               const std::function<void(const OnlineJam&)>& on_end) {
  if (!(file_window > 0) || !(t0_ > 0)) return;
  if (merge_ == 0) {
    merge_ = std::max(1, int(std::lround(window_over_t0_ * t0_ / file_window)));
    w_ = merge_ * file_window;
  }
  // Window i is complete when file windows [i k, (i+1) k) are, i.e. mass has an entry after them.
  const long complete = mass.empty() ? 0 : long(mass.size() - 1) / merge_;
  for (; next_ < complete; ++next_) {
    double m = 0;
    for (int q = 0; q < merge_; ++q) m += mass[size_t(next_ * merge_ + q)];
    const double ts = t_begin + double(next_) * w_;
    if (m <= 0) {
      if (cur_.windows == 0) {
        cur_ = OnlineJam{ts, -1, 0, false};
        censored_ = next_ == 0;
      }
      ++cur_.windows;
      if (!censored_ && !cur_.qualified && cur_.windows * w_ >= min_s * (1 - 1e-9)) {
        cur_.qualified = true;
        if (on_long) on_long(cur_);
      }
    } else if (cur_.windows > 0) {
      cur_.t_end = ts;
      if (!censored_) {
        finished_.push_back(cur_);
        if (cur_.qualified && on_end) on_end(cur_);
      }
      cur_ = OnlineJam{};
      censored_ = false;
    }
  }
}

struct JamClipper::Open {
  size_t clip = 0;  // index into clips_
  std::unique_ptr<FfmpegPipe> pipe;
  double last_t = -1e300;
};

JamClipper::JamClipper(const JamClipOptions& opt, ClipFrameFn frame_fn)
    : opt_(opt), frame_fn_(std::move(frame_fn)), det_(opt.t0, opt.window_over_t0) {
  std::filesystem::create_directories(opt_.dir);
}

JamClipper::~JamClipper() {
  try {
    if (!finished_) finish(ring_.empty() ? 0.0 : ring_.back().time);
  } catch (...) {
  }
}

double JamClipper::ring_length_s() const {
  return (opt_.before_over_t0 + opt_.min_over_t0 + opt_.frame_interval_over_t0) * opt_.t0 + 2 * det_.window_s() +
         2 * opt_.window_over_t0 * opt_.t0;
}

ViewOptions JamClipper::frame_view(const record::Snapshot& s, const ClipInfo& c) const {
  ViewOptions v = opt_.view;
  v.chains = true;
  const double eps = 1e-9 * opt_.t0;  // frame times and window edges are sums of rounded steps
  v.jam_active = s.time >= c.t_start - eps && (c.t_end < 0 || s.time < c.t_end - eps);
  v.jam_duration_s = v.jam_active ? s.time - c.t_start : 0.0;
  char buf[128];
  const size_t n = size_t(&c - clips_.data());
  if (c.t_end >= 0)
    std::snprintf(buf, sizeof buf, "jam %zu: t_start = %.4f ms, dt_j/t0 = %.2f", n, c.t_start * 1e3,
                  c.duration_over_t0(opt_.t0));
  else
    std::snprintf(buf, sizeof buf, "jam %zu: t_start = %.4f ms", n, c.t_start * 1e3);
  v.extra_overlay.emplace_back(buf);
  return v;
}

void JamClipper::write(Open& o, const record::Snapshot& s) {
  if (s.time <= o.last_t) return;
  ClipInfo& c = clips_[o.clip];
  frame_fn_(s, frame_view(s, c), rgba_);
  o.pipe->write_frame(rgba_.data());
  if (c.frames == 0) c.clip_from = s.time;
  c.clip_to = s.time;
  ++c.frames;
  o.last_t = s.time;
}

void JamClipper::open_clip(const OnlineJam& j) {
  ClipInfo c;
  char name[32];
  std::snprintf(name, sizeof name, "jam_%03zu.mp4", clips_.size());
  c.file = name;
  c.t_start = j.t_start;
  clips_.push_back(c);
  auto o = std::make_unique<Open>();
  o->clip = clips_.size() - 1;
  o->pipe = std::make_unique<FfmpegPipe>((std::filesystem::path(opt_.dir) / name).string(), opt_.width, opt_.height,
                                         opt_.fps);
  const double from = j.t_start - opt_.before_over_t0 * opt_.t0;
  for (const auto& s : ring_)
    if (s.time >= from - 1e-12) write(*o, s);
  open_.push_back(std::move(o));
}

void JamClipper::close(Open& o) {
  o.pipe->close();
  o.pipe.reset();
}

void JamClipper::update_flow(double t_begin, double file_window, const std::vector<double>& mass) {
  det_.update(
      t_begin, file_window, mass, opt_.min_over_t0 * opt_.t0, [&](const OnlineJam& j) { open_clip(j); },
      [&](const OnlineJam& j) {
        for (auto& o : open_)
          if (clips_[o->clip].t_start == j.t_start && clips_[o->clip].t_end < 0) clips_[o->clip].t_end = j.t_end;
      });
}

void JamClipper::add_frame(const record::Snapshot& s) {
  ring_.push_back(s);
  while (!ring_.empty() && ring_.front().time < s.time - ring_length_s()) ring_.pop_front();
  for (auto& o : open_) write(*o, s);
  // Clips whose "after" part is complete are closed.
  for (size_t i = 0; i < open_.size();) {
    const ClipInfo& c = clips_[open_[i]->clip];
    if (c.t_end >= 0 && s.time >= c.t_end + opt_.after_over_t0 * opt_.t0 - 1e-12) {
      close(*open_[i]);
      open_.erase(open_.begin() + long(i));
    } else {
      ++i;
    }
  }
}

void JamClipper::finish(double t_end) {
  if (finished_) return;
  finished_ = true;
  for (auto& o : open_) {
    ClipInfo& c = clips_[o->clip];
    if (c.t_end < 0) {
      c.t_end = t_end;
      c.censored = true;
    }
    close(*o);
  }
  open_.clear();
  write_file_atomic((std::filesystem::path(opt_.dir) / "index.json").string(), index_json().dump(2) + "\n");
}

nlohmann::json JamClipper::index_json() const {
  nlohmann::json clips = nlohmann::json::array();
  for (const auto& c : clips_)
    clips.push_back({{"file", c.file},
                     {"t_start", c.t_start},
                     {"t_end", c.t_end},
                     {"duration_over_t0", c.t_end >= 0 ? c.duration_over_t0(opt_.t0) : 0.0},
                     {"clip_t_from", c.clip_from},
                     {"clip_t_to", c.clip_to},
                     {"frames", c.frames},
                     {"censored", c.censored}});
  return {{"t0", opt_.t0},
          {"window_over_t0", opt_.window_over_t0},
          {"min_over_t0", opt_.min_over_t0},
          {"before_over_t0", opt_.before_over_t0},
          {"after_over_t0", opt_.after_over_t0},
          {"frame_interval_over_t0", opt_.frame_interval_over_t0},
          {"fps", opt_.fps},
          {"n_clips", clips_.size()},
          {"clips", clips}};
}

}  // namespace spreadlab::render
