// Snapshots: the state at a fixed interval of simulated time, for replay (window, headless
// renderer) and restart of the clump poses. File RUNDIR/snapshots/snap_NNNNNN.bin, written
// atomically; the binary layout (little-endian) is documented in docs/run-directory.md:
//   "SPLSNAP1", u32 version (1), u32 0,
//   f64 time, D, U, gap, blade_x_front, blade_z_edge, blade_speed, blade_thickness,
//       blade_height, width, length, cylinder_d, t0,
//   u64 n_clumps, u64 n_spheres, u64 n_contacts,
//   per clump:   f64 pos[3], f64 quat[4] (w,x,y,z), f64 vel[3], f64 omega[3], i32 class,
//                f32 d_v (m), u32 first_sphere, u32 n_spheres
//   per sphere:  f32 pos[3] (m, y wrapped into [0, width)), f32 radius (m), u32 clump
//   per contact: u32 sphere_a, u32 sphere_b, f32 normal force (N) — touching sphere pairs
//                of different clumps
//   u64 FNV-1a checksum of all preceding bytes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/model.h"
#include "engine/core/state.h"

namespace spreadlab::record {

struct Snapshot {
  double time = 0, D = 0, U = 0, gap = 0, blade_x_front = 0, blade_z_edge = 0, blade_speed = 0;
  double blade_thickness = 0, blade_height = 0, width = 0, length = 0, cylinder_d = 0, t0 = 0;
  struct Clump {
    double pos[3], quat[4], vel[3], omega[3];
    int32_t size_class;
    float d_v;
    uint32_t first_sphere, n_spheres;
  };
  struct Sphere {
    float pos[3], radius;
    uint32_t clump;
  };
  struct Contact {
    uint32_t a, b;
    float fn;
  };
  std::vector<Clump> clumps;
  std::vector<Sphere> spheres;
  std::vector<Contact> contacts;
};

struct SnapshotMeta {  // the case values a snapshot carries besides the state
  double D, U, gap, t0, width, length, cylinder_d;
};

Snapshot make_snapshot(const Model& m, const State& s, const SnapshotMeta& meta);
std::string encode_snapshot(const Snapshot& snap);
Snapshot decode_snapshot(const std::string& data, const std::string& origin);
Snapshot read_snapshot(const std::string& path);
// Sorted snapshot files of a run directory.
std::vector<std::string> list_snapshots(const std::string& run_dir);
// ParaView PolyData (.vtp, ASCII): one point per sphere with radius, clump id, class, velocity.
std::string snapshot_vtp(const Snapshot& snap);

}  // namespace spreadlab::record
