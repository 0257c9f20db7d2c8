// Movies of jamming events while a run goes on (rendering.md "Movies of jamming events").
//
// OnlineJamDetector: analysis A6 on the mass-flow windows as they complete (a FlowRecorder's
// t_begin, window, mass; the last entry is the window in progress and is not used). Analysis
// windows are window_over_t0 * t0 (file windows merged k at a time, k = round(w / file window));
// a jam is a maximal run of zero-mass windows. A run that starts at the first window is censored
// (the flow was not yet established: A6 leaves it out) and never reported.
//
// JamClipper: keeps a ring buffer of recent snapshots (the "before" part) and, as soon as a zero
// run has lasted min_over_t0 * t0, opens a clip DIR/jam_NNN.mp4 that starts before_over_t0 * t0
// before the jam started (from the ring buffer) and runs until after_over_t0 * t0 after the jam
// ended (the arch collapses, the burst passes). Frames are rendered by a caller-supplied
// function (camera on the gap, chains on, jam marker), so the clipper has no GL of its own and
// can be driven by synthetic data in tests. index.json lists the clips.
#pragma once
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/record/snapshot.h"
#include "render/engine_view/snapshot_view.h"

namespace spreadlab::render {

struct OnlineJam {
  double t_start = 0, t_end = -1;  // s; t_end < 0 while it goes on
  int windows = 0;
  bool qualified = false;          // lasted at least the clip threshold
};

class OnlineJamDetector {
 public:
  OnlineJamDetector(double t0, double window_over_t0 = 0.01) : t0_(t0), window_over_t0_(window_over_t0) {}
  // Processes the newly completed windows. Calls on_long(jam) once when a zero run reaches
  // min_s, and on_end(jam) when a run that reached it ends.
  void update(double t_begin, double file_window, const std::vector<double>& mass, double min_s,
              const std::function<void(const OnlineJam&)>& on_long,
              const std::function<void(const OnlineJam&)>& on_end);
  // The current zero run (windows > 0) or none.
  const OnlineJam& current() const { return cur_; }
  bool in_jam() const { return cur_.windows > 0; }
  double window_s() const { return w_; }
  // Every finished (uncensored) zero run seen, any length.
  const std::vector<OnlineJam>& finished() const { return finished_; }

 private:
  double t0_, window_over_t0_;
  double w_ = 0;
  int merge_ = 0;
  long next_ = 0;      // next analysis window to process
  bool censored_ = false;
  OnlineJam cur_;
  std::vector<OnlineJam> finished_;
};

struct JamClipOptions {
  std::string dir;                  // clips and index.json go here
  double t0 = 0;                    // s
  double window_over_t0 = 0.01;     // A6 analysis window
  double min_over_t0 = 0.1;         // jams at least this long get a clip
  double before_over_t0 = 0.1;      // clip starts this long before the jam
  double after_over_t0 = 0.15;      // ... and ends this long after it
  double frame_interval_over_t0 = 0.01;  // simulated time between clip frames
  double fps = 25;                  // playback
  int width = 1280, height = 720;
  ViewOptions view;                 // colour mode etc. of the clip frames (chains are forced on)
};

// rgba_gl: width*height*4 bytes, GL order (bottom row first), as HeadlessRenderer::read_rgba_gl.
using ClipFrameFn = std::function<void(const record::Snapshot&, const ViewOptions&, std::vector<uint8_t>& rgba_gl)>;

struct ClipInfo {
  std::string file;                 // relative to the clip folder
  double t_start = 0, t_end = -1;   // the jam, s
  double clip_from = 0, clip_to = 0;  // s, first and last frame's time
  int frames = 0;
  bool censored = false;            // the run ended during the jam
  double duration_over_t0(double t0) const { return (t_end - t_start) / t0; }
};

class JamClipper {
 public:
  JamClipper(const JamClipOptions& opt, ClipFrameFn frame_fn);
  ~JamClipper();
  // Feeds the flow recorder's windows (call before add_frame at each clip frame time).
  void update_flow(double t_begin, double file_window, const std::vector<double>& mass);
  // One snapshot at the clip frame rate: kept in the ring buffer and written to open clips.
  void add_frame(const record::Snapshot& s);
  // Ends the run at time t: a jam going on is closed (censored), open clips are finished, the
  // index is written. Idempotent.
  void finish(double t_end);

  const std::vector<ClipInfo>& clips() const { return clips_; }
  const OnlineJamDetector& detector() const { return det_; }
  nlohmann::json index_json() const;
  // The ring buffer's length in simulated time (before + threshold + two windows + a frame).
  double ring_length_s() const;

 private:
  struct Open;
  void open_clip(const OnlineJam& j);
  void write(Open& o, const record::Snapshot& s);
  void close(Open& o);
  ViewOptions frame_view(const record::Snapshot& s, const ClipInfo& c) const;

  JamClipOptions opt_;
  ClipFrameFn frame_fn_;
  OnlineJamDetector det_;
  std::deque<record::Snapshot> ring_;
  std::vector<std::unique_ptr<Open>> open_;
  std::vector<ClipInfo> clips_;
  std::vector<uint8_t> rgba_;
  bool finished_ = false;
};

}  // namespace spreadlab::render
