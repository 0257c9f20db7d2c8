#include "render/engine_view/render_driver.h"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "engine/analysis/flow_csv.h"
#include "engine/analysis/jams.h"
#include "engine/record/session.h"
#include "engine/record/snapshot.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"
#include "render/engine_view/patch_images.h"
#include "render/ffmpeg_pipe.h"
#include "render/gl_context.h"
#include "render/headless.h"
#include "render/image_io.h"

namespace spreadlab::render {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void check_job(const RenderJob& job) {
  if (job.out.empty()) throw InputError("render: --out DIR is required");
  if (job.width < 16 || job.height < 16 || job.width > 8192 || job.height > 8192)
    throw InputError("render: --width/--height must be within 16..8192");
  if (!(job.fps > 0)) throw InputError("render: --fps must be > 0");
  if (!(job.frame_interval_over_t0 >= 0)) throw InputError("render: --frame-interval-over-t0 must be >= 0");
  if (!(job.jam.min_over_t0 > 0)) throw InputError("render: --jam-min-over-t0 must be > 0");
  if (!(job.jam.frame_interval_over_t0 > 0)) throw InputError("render: --jam-frame-interval-over-t0 must be > 0");
}

// The main frame sink: PNG frames and/or the movie, and the timing of the whole path.
class FrameWriter {
 public:
  FrameWriter(const RenderJob& job, HeadlessRenderer& r) : job_(job), r_(r) {
    if (job.frames) fs::create_directories(fs::path(job.out) / "frames");
    if (job.movie) {
      fs::create_directories(job.out);
      movie_path_ = (fs::path(job.out) / "movie.mp4").string();
      pipe_ = std::make_unique<FfmpegPipe>(movie_path_, r.width(), r.height(), job.fps);
    }
  }
  // Draws one frame of `s` with the job's camera and writes it.
  void frame(const record::Snapshot& s, const ViewOptions& vo) {
    const auto t0 = Clock::now();
    const SceneView v = scene_view_from_snapshot(s, vo);
    Camera cam = camera_preset(job_.camera, v, r_.aspect());
    r_.draw(v, cam, job_.render);
    if (pipe_) {
      r_.read_rgba_gl(buf_);
      draw_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      pipe_->write_frame(buf_.data());
    }
    if (job_.frames) {
      if (!pipe_) {
        r_.read_rgba(buf_);
        draw_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      } else {
        flip_rows(buf_.data(), r_.width(), r_.height());
      }
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06d.png", n_);
      write_png((fs::path(job_.out) / "frames" / name).string(), r_.width(), r_.height(), buf_.data());
    }
    if (!pipe_ && !job_.frames) draw_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    ++n_;
  }
  void close() {
    if (pipe_) pipe_->close();
  }
  int frames() const { return n_; }
  double mean_ms() const { return n_ > 0 ? draw_ms_ / n_ : 0.0; }
  const std::string& movie() const { return movie_path_; }

 private:
  const RenderJob& job_;
  HeadlessRenderer& r_;
  std::unique_ptr<FfmpegPipe> pipe_;
  std::string movie_path_;
  std::vector<uint8_t> buf_;
  int n_ = 0;
  double draw_ms_ = 0;
};

ClipFrameFn clip_frame_fn(HeadlessRenderer& r, const RenderJob& job) {
  return [&r, &job](const record::Snapshot& s, const ViewOptions& vo, std::vector<uint8_t>& rgba) {
    const SceneView v = scene_view_from_snapshot(s, vo);
    RenderOptions ro = job.render;
    ro.show_chains = true;
    r.draw(v, camera_preset(CameraPreset::GapCloseUp, v, r.aspect()), ro);
    r.read_rgba_gl(rgba);
  };
}

JamClipOptions clip_options(const RenderJob& job, double t0) {
  JamClipOptions o = job.jam;
  o.dir = (fs::path(job.out) / "jams").string();
  o.t0 = t0;
  o.width = job.width;
  o.height = job.height;
  o.fps = job.fps;
  o.view = job.view;
  o.view.chains = true;
  return o;
}

std::unique_ptr<HeadlessRenderer> make_renderer(const RenderJob& job) {
  keep_freed_memory_for_software_gl();  // llvmpipe's per-frame scene allocations (gl_context.h)
  return std::make_unique<HeadlessRenderer>(job.width, job.height, job.backend, job.samples);
}

struct ProgressLine {
  bool enabled;
  bool tty = ::isatty(2) != 0;
  Clock::time_point last = Clock::now();
  void show(const char* what, double f, int frames, int clips) {
    if (!enabled) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last).count() < (tty ? 0.5 : 10.0) && f < 1.0) return;
    last = now;
    std::fprintf(stderr, tty ? "\r%s: %5.1f%%, %d frames, %d jam clips   " : "%s: %.1f%%, %d frames, %d jam clips\n", what,
                 100.0 * f, frames, clips);
    if (tty && f >= 1.0) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }
};

// The patch map and overlay of a run directory's layer.csv into the result; a layer the
// analysis rejects leaves them out with one line (frames and movie are still written).
void add_patch_images(RenderResult& res, const std::string& run_dir, const RenderJob& job,
                      HeadlessRenderer& renderer, const record::Snapshot& last) {
  try {
    const PatchImages pi = write_patch_images(run_dir, job.out, renderer, last, job.render);
    res.patch_map = pi.map;
    res.patch_overlay = pi.overlay;
  } catch (const InputError& e) {
    std::fprintf(stderr, "render: no patch maps: %s\n", e.what());
  }
}

}  // namespace

RenderResult render_scene(const scene::Scene& sc, const RenderJob& job) {
  check_job(job);
  const int threads = job.threads > 0 ? job.threads : int(sc.integer("run.threads"));
  if (threads > 0) omp_set_num_threads(threads);
  fs::create_directories(job.out);
  record::SpreadingSession session(sc, job.write_run ? (fs::path(job.out) / "run").string() : std::string());
  ProgressLine prog{job.progress};
  session.start([&](const std::string& ph, double f) {
    if (job.progress && (f >= 1.0 || prog.tty)) {
      std::fprintf(stderr, prog.tty ? "\r%s: %5.1f%%   " : "%s: %.1f%%\n", ph.c_str(), 100 * f);
      if (prog.tty && f >= 1.0) std::fprintf(stderr, "\n");
    }
  });
  const auto wall0 = Clock::now();
  auto renderer = make_renderer(job);
  RenderResult res;
  res.gl_renderer = renderer->context().gl_renderer();
  const double t0 = session.params().t0;
  FrameWriter out(job, *renderer);
  std::unique_ptr<JamClipper> clipper;
  if (job.jams) clipper = std::make_unique<JamClipper>(clip_options(job, t0), clip_frame_fn(*renderer, job));

  const State& st = session.world().state();
  const double frame_dt = job.frame_interval_over_t0 * t0;
  const double clip_dt = job.jam.frame_interval_over_t0 * t0;
  double next_frame = st.time, next_clip = st.time;
  const bool main_frames = job.frames || job.movie;
  int64_t steps = 0;
  auto emit = [&](bool last) {
    const double t = st.time;
    if (clipper && (t >= next_clip - 1e-15 || last)) {
      const auto& fl = session.flow();
      clipper->update_flow(fl.t_begin, fl.window, fl.mass);
      clipper->add_frame(session.snapshot());
      while (next_clip <= t + 1e-15) next_clip += clip_dt;
    }
    if (main_frames && (t >= next_frame - 1e-15 || last)) {
      ViewOptions vo = job.view;
      if (clipper && clipper->detector().in_jam()) {
        const OnlineJam& j = clipper->detector().current();
        vo.jam_active = j.windows * clipper->detector().window_s() >= job.jam.min_over_t0 * t0;
        vo.jam_duration_s = t - j.t_start;
      }
      out.frame(session.snapshot(), vo);
      if (frame_dt > 0)
        while (next_frame <= t + 1e-15) next_frame += frame_dt;
    }
  };
  emit(false);
  while (!session.done()) {
    session.step();
    ++steps;
    emit(session.done());
    if ((steps & 255) == 0) prog.show("render", session.progress(), out.frames(), clipper ? int(clipper->clips().size()) : 0);
  }
  prog.show("render", 1.0, out.frames(), clipper ? int(clipper->clips().size()) : 0);
  out.close();
  if (clipper) {
    clipper->finish(st.time);
    res.clips = clipper->clips();
    res.jam_index = (fs::path(job.out) / "jams" / "index.json").string();
  }
  if (job.write_run) {
    const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
    session.finish(wall, steps);
    if (job.patches) add_patch_images(res, session.out_dir(), job, *renderer, session.snapshot());
  }
  res.frames = out.frames();
  res.movie = out.movie();
  res.draw_ms_mean = out.mean_ms();
  return res;
}

RenderResult render_run_dir(const std::string& run_dir, const RenderJob& job) {
  check_job(job);
  const std::vector<std::string> snaps = record::list_snapshots(run_dir);
  if (snaps.empty()) throw InputError(run_dir + ": no snapshots (snapshots/snap_NNNNNN.bin) to replay");
  fs::create_directories(job.out);
  auto renderer = make_renderer(job);
  RenderResult res;
  res.gl_renderer = renderer->context().gl_renderer();
  FrameWriter out(job, *renderer);
  ProgressLine prog{job.progress};

  // Jams of the run's flow file (A6), for the marker and the clips.
  std::vector<analysis::Jam> jams;
  record::Snapshot first = record::read_snapshot(snaps.front());
  const double t0 = first.t0;
  const fs::path flow_path = fs::path(run_dir) / "flow.csv";
  if (job.jams) {
    if (!fs::exists(flow_path)) throw InputError(run_dir + ": --jams needs flow.csv (a finished run)");
    analysis::JamParams jp;
    jp.t0 = t0;
    jp.window_over_t0 = job.jam.window_over_t0;
    const analysis::JamResult jr = analysis::analyse_jams(analysis::read_flow_csv(flow_path.string()), jp);
    for (const auto& j : jr.jams)
      if (j.duration_s >= job.jam.min_over_t0 * t0 * (1 - 1e-9)) jams.push_back(j);
  }
  auto jam_at = [&](double t) -> const analysis::Jam* {
    for (const auto& j : jams)
      if (t >= j.t_start && t < j.t_start + j.duration_s) return &j;
    return nullptr;
  };

  double next_frame = -1e300;
  record::Snapshot last;
  const bool main_frames = job.frames || job.movie;
  std::vector<double> times;
  times.reserve(snaps.size());
  for (size_t i = 0; i < snaps.size(); ++i) {
    record::Snapshot s = i == 0 ? first : record::read_snapshot(snaps[i]);
    times.push_back(s.time);
    if (main_frames && (s.time >= next_frame - 1e-15 || i + 1 == snaps.size())) {
      ViewOptions vo = job.view;
      if (const analysis::Jam* j = jam_at(s.time)) {
        vo.jam_active = true;
        vo.jam_duration_s = s.time - j->t_start;
      }
      out.frame(s, vo);
      next_frame = s.time + job.frame_interval_over_t0 * t0;
    }
    prog.show("replay", double(i + 1) / double(snaps.size()), out.frames(), 0);
    if (i + 1 == snaps.size()) last = std::move(s);
  }
  out.close();

  if (job.jams) {
    // Clips of the snapshots around each jam (replay has only the run's snapshot interval).
    JamClipOptions co = clip_options(job, t0);
    fs::create_directories(co.dir);
    nlohmann::json clips = nlohmann::json::array();
    const ClipFrameFn fn = clip_frame_fn(*renderer, job);
    std::vector<uint8_t> rgba;
    for (size_t k = 0; k < jams.size(); ++k) {
      const auto& j = jams[k];
      const double from = j.t_start - co.before_over_t0 * t0, to = j.t_start + j.duration_s + co.after_over_t0 * t0;
      std::vector<size_t> pick;
      for (size_t i = 0; i < times.size(); ++i)
        if (times[i] >= from && times[i] <= to) pick.push_back(i);
      if (pick.empty()) {  // snapshots sparser than the jam: the nearest one
        size_t best = 0;
        for (size_t i = 1; i < times.size(); ++i)
          if (std::abs(times[i] - j.t_start) < std::abs(times[best] - j.t_start)) best = i;
        pick.push_back(best);
      }
      ClipInfo c;
      char name[32];
      std::snprintf(name, sizeof name, "jam_%03zu.mp4", k);
      c.file = name;
      c.t_start = j.t_start;
      c.t_end = j.t_start + j.duration_s;
      FfmpegPipe pipe((fs::path(co.dir) / name).string(), job.width, job.height, co.fps);
      for (size_t i : pick) {
        const record::Snapshot s = record::read_snapshot(snaps[i]);
        ViewOptions vo = co.view;
        vo.jam_active = s.time >= c.t_start && s.time < c.t_end;
        vo.jam_duration_s = vo.jam_active ? s.time - c.t_start : 0.0;
        char buf[96];
        std::snprintf(buf, sizeof buf, "jam %zu: dt_j/t0 = %.2f (replay)", k, c.duration_over_t0(t0));
        vo.extra_overlay.emplace_back(buf);
        fn(s, vo, rgba);
        pipe.write_frame(rgba.data());
        if (c.frames == 0) c.clip_from = s.time;
        c.clip_to = s.time;
        ++c.frames;
      }
      pipe.close();
      res.clips.push_back(c);
      clips.push_back({{"file", c.file}, {"t_start", c.t_start}, {"t_end", c.t_end},
                       {"duration_over_t0", c.duration_over_t0(t0)}, {"clip_t_from", c.clip_from},
                       {"clip_t_to", c.clip_to}, {"frames", c.frames}, {"censored", false}});
    }
    const nlohmann::json index = {{"t0", t0}, {"window_over_t0", co.window_over_t0}, {"min_over_t0", co.min_over_t0},
                                  {"before_over_t0", co.before_over_t0}, {"after_over_t0", co.after_over_t0},
                                  {"source", "replay of " + run_dir}, {"n_clips", clips.size()}, {"clips", clips}};
    res.jam_index = (fs::path(co.dir) / "index.json").string();
    write_file_atomic(res.jam_index, index.dump(2) + "\n");
  }

  if (job.patches && fs::exists(fs::path(run_dir) / "layer.csv")) add_patch_images(res, run_dir, job, *renderer, last);
  res.frames = out.frames();
  res.movie = out.movie();
  res.draw_ms_mean = out.mean_ms();
  return res;
}

}  // namespace spreadlab::render
