#include "engine/record/snapshot.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/record/bytes.h"

namespace spreadlab::record {

namespace {
constexpr char kMagic[8] = {'S', 'P', 'L', 'S', 'N', 'A', 'P', '1'};
}

Snapshot make_snapshot(const Model& m, const State& s, const SnapshotMeta& meta) {
  Snapshot o;
  o.time = s.time;
  o.D = meta.D;
  o.U = meta.U;
  o.gap = meta.gap;
  o.t0 = meta.t0;
  o.width = meta.width;
  o.length = meta.length;
  o.cylinder_d = meta.cylinder_d;
  o.blade_x_front = s.blade.x_front;
  o.blade_z_edge = s.blade.z_edge;
  o.blade_speed = s.blade.speed;
  o.blade_thickness = m.blade.thickness;
  o.blade_height = m.blade.height;
  o.clumps.resize(s.n_clumps());
  for (size_t c = 0; c < s.n_clumps(); ++c) {
    const ClumpType& t = m.types[static_cast<size_t>(s.clump_type[c])];
    Snapshot::Clump& k = o.clumps[c];
    const Vec3 p = s.pos[c], v = s.vel[c], w = s.omega[c];
    const Quat q = s.quat[c];
    const double pa[3] = {p.x, p.y, p.z}, va[3] = {v.x, v.y, v.z}, wa[3] = {w.x, w.y, w.z},
                 qa[4] = {q.w, q.x, q.y, q.z};
    std::memcpy(k.pos, pa, sizeof pa);
    std::memcpy(k.vel, va, sizeof va);
    std::memcpy(k.omega, wa, sizeof wa);
    std::memcpy(k.quat, qa, sizeof qa);
    k.size_class = t.shape.size_class;
    k.d_v = static_cast<float>(t.shape.d_v());
    k.first_sphere = static_cast<uint32_t>(s.clump_first_sphere[c]);
    k.n_spheres = static_cast<uint32_t>(s.clump_first_sphere[c + 1] - s.clump_first_sphere[c]);
  }
  o.spheres.resize(s.n_spheres());
  const double W = m.domain.periodic_y ? m.domain.width : 0;
  for (size_t i = 0; i < s.n_spheres(); ++i) {
    Vec3 p = s.sphere_pos[i];
    if (W > 0) p.y -= W * std::floor(p.y / W);
    o.spheres[i] = {{static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)},
                    static_cast<float>(s.sphere_radius[i]), static_cast<uint32_t>(s.sphere_clump[i])};
  }
  const NeighbourList& nb = s.nb;
  if (nb.valid)
    for (size_t i = 0; i + 1 < nb.start.size(); ++i)
      for (uint32_t k = nb.start[i]; k < nb.start[i + 1]; ++k) {
        if (!nb.touching[k]) continue;
        Vec3 d = s.sphere_pos[i] - s.sphere_pos[nb.j[k]];
        d.y = min_image(d.y, W);
        const double dn = norm(d);
        const double fn = dn > 0 ? std::abs(dot(nb.force(k), (1.0 / dn) * d)) : 0.0;
        o.contacts.push_back({static_cast<uint32_t>(i), nb.j[k], static_cast<float>(fn)});
      }
  return o;
}

std::string encode_snapshot(const Snapshot& s) {
  std::string out;
  put_bytes(out, kMagic, 8);
  put_pod<uint32_t>(out, 1);
  put_pod<uint32_t>(out, 0);
  for (double v : {s.time, s.D, s.U, s.gap, s.blade_x_front, s.blade_z_edge, s.blade_speed, s.blade_thickness,
                   s.blade_height, s.width, s.length, s.cylinder_d, s.t0})
    put_pod(out, v);
  put_pod<uint64_t>(out, s.clumps.size());
  put_pod<uint64_t>(out, s.spheres.size());
  put_pod<uint64_t>(out, s.contacts.size());
  for (const auto& c : s.clumps) {
    put_bytes(out, c.pos, sizeof c.pos);
    put_bytes(out, c.quat, sizeof c.quat);
    put_bytes(out, c.vel, sizeof c.vel);
    put_bytes(out, c.omega, sizeof c.omega);
    put_pod(out, c.size_class);
    put_pod(out, c.d_v);
    put_pod(out, c.first_sphere);
    put_pod(out, c.n_spheres);
  }
  for (const auto& p : s.spheres) {
    put_bytes(out, p.pos, sizeof p.pos);
    put_pod(out, p.radius);
    put_pod(out, p.clump);
  }
  for (const auto& k : s.contacts) {
    put_pod(out, k.a);
    put_pod(out, k.b);
    put_pod(out, k.fn);
  }
  put_pod(out, fnv64(out.data(), out.size()));
  return out;
}

Snapshot decode_snapshot(const std::string& in, const std::string& origin) {
  Snapshot s;
  size_t pos = 0;
  char magic[8];
  get_bytes(in, pos, magic, 8, origin);
  if (std::memcmp(magic, kMagic, 8) != 0) throw InputError(origin + ": not a spreadlab snapshot");
  uint32_t version = 0, reserved = 0;
  get_pod(in, pos, version, origin);
  get_pod(in, pos, reserved, origin);
  if (version != 1) throw InputError(origin + ": snapshot version " + std::to_string(version) + " is not supported");
  for (double* v : {&s.time, &s.D, &s.U, &s.gap, &s.blade_x_front, &s.blade_z_edge, &s.blade_speed,
                    &s.blade_thickness, &s.blade_height, &s.width, &s.length, &s.cylinder_d, &s.t0})
    get_pod(in, pos, *v, origin);
  uint64_t nc = 0, ns = 0, nk = 0;
  get_pod(in, pos, nc, origin);
  get_pod(in, pos, ns, origin);
  get_pod(in, pos, nk, origin);
  const size_t left = in.size() - pos;
  if (nc > left / 100 || ns > left / 20 || nk > left / 12) throw InputError(origin + ": corrupt snapshot (sizes)");
  s.clumps.resize(nc);
  for (auto& c : s.clumps) {
    get_bytes(in, pos, c.pos, sizeof c.pos, origin);
    get_bytes(in, pos, c.quat, sizeof c.quat, origin);
    get_bytes(in, pos, c.vel, sizeof c.vel, origin);
    get_bytes(in, pos, c.omega, sizeof c.omega, origin);
    get_pod(in, pos, c.size_class, origin);
    get_pod(in, pos, c.d_v, origin);
    get_pod(in, pos, c.first_sphere, origin);
    get_pod(in, pos, c.n_spheres, origin);
  }
  s.spheres.resize(ns);
  for (auto& p : s.spheres) {
    get_bytes(in, pos, p.pos, sizeof p.pos, origin);
    get_pod(in, pos, p.radius, origin);
    get_pod(in, pos, p.clump, origin);
    if (p.clump >= nc) throw InputError(origin + ": corrupt snapshot (sphere clump index)");
  }
  s.contacts.resize(nk);
  for (auto& k : s.contacts) {
    get_pod(in, pos, k.a, origin);
    get_pod(in, pos, k.b, origin);
    get_pod(in, pos, k.fn, origin);
    if (k.a >= ns || k.b >= ns) throw InputError(origin + ": corrupt snapshot (contact index)");
  }
  const uint64_t want = fnv64(in.data(), pos);
  uint64_t got = 0;
  get_pod(in, pos, got, origin);
  if (got != want) throw InputError(origin + ": snapshot checksum mismatch (corrupt file)");
  return s;
}

Snapshot read_snapshot(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open snapshot");
  std::stringstream ss;
  ss << f.rdbuf();
  return decode_snapshot(ss.str(), path);
}

std::vector<std::string> list_snapshots(const std::string& run_dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  const fs::path dir = fs::path(run_dir) / "snapshots";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("snap_", 0) == 0 && e.path().extension() == ".bin") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string snapshot_vtp(const Snapshot& s) {
  std::ostringstream o;
  o.precision(9);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData>\n<Piece NumberOfPoints=\"" << s.spheres.size()
    << "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    << "<PointData Scalars=\"radius\">\n<DataArray type=\"Float32\" Name=\"radius\" format=\"ascii\">\n";
  for (const auto& p : s.spheres) o << p.radius << "\n";
  o << "</DataArray>\n<DataArray type=\"UInt32\" Name=\"clump\" format=\"ascii\">\n";
  for (const auto& p : s.spheres) o << p.clump << "\n";
  o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"class\" format=\"ascii\">\n";
  for (const auto& p : s.spheres) o << s.clumps[p.clump].size_class << "\n";
  o << "</DataArray>\n<DataArray type=\"Float32\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& p : s.spheres) {
    const auto& c = s.clumps[p.clump];
    o << c.vel[0] << " " << c.vel[1] << " " << c.vel[2] << "\n";
  }
  o << "</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& p : s.spheres) o << p.pos[0] << " " << p.pos[1] << " " << p.pos[2] << "\n";
  o << "</DataArray>\n</Points>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  return o.str();
}

}  // namespace spreadlab::record
