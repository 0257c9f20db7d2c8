// The shape set as data (assets/shapes/shapes.json) and the scaling of templates to a size.
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/scene/powder.h"
#include "engine/scene/powder_internal.h"
#include "engine/util/errors.h"

namespace spreadlab::powder {

namespace {

constexpr const char* kFormat = "spreadlab-shapes/1";

// v rounded to 1/inv (a short decimal in the file)
double round_to(double v, double inv) { return std::round(v * inv) / inv; }

const ShapeTemplate& get(const ShapeSet& s, int cls, int index) {
  if (cls < 0 || cls >= static_cast<int>(s.classes.size()) || index < 0 ||
      index >= static_cast<int>(s.classes[cls].size()))
    throw InputError("powder: no shape template class " + std::to_string(cls) + " index " +
                     std::to_string(index) + " (the shape set has " + std::to_string(s.classes.size()) +
                     " classes)");
  return s.classes[cls][index];
}

using json = nlohmann::json;

struct Reader {
  std::string path;
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path + ": " + what); }
  const json& key(const json& o, const char* k, const std::string& where) const {
    if (!o.is_object()) fail(where + " must be an object");
    auto it = o.find(k);
    if (it == o.end()) fail(where + (where.empty() ? "" : ": ") + "missing key '" + k + "'");
    return *it;
  }
  double number(const json& v, const std::string& where) const {
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(where + " must be a finite number");
    return v.get<double>();
  }
  long long integer(const json& v, const std::string& where) const {
    if (!v.is_number_integer()) fail(where + " must be an integer");
    return v.get<long long>();
  }
  std::string string(const json& v, const std::string& where) const {
    if (!v.is_string()) fail(where + " must be a string");
    return v.get<std::string>();
  }
};

}  // namespace

void derive(ShapeTemplate& t) {
  const ClumpTemplate T = make_clump_template(t.spheres);
  const double da = std::sqrt(4.0 * projected_area(t.spheres) / std::numbers::pi);
  t.dv_over_da = T.d_v() / da;
  t.aspect_ratio = aspect_ratio_of(T);
  t.min_radius = T.min_radius();
}

std::string shapes_json(const ShapeSet& s) {
  std::ostringstream o;
  std::vector<double> edges_um;
  for (double e : s.class_edges) edges_um.push_back(round_to(e * 1e6, 1e9));
  o << "{\n";
  o << "  \"format\": " << json(kFormat).dump() << ",\n";
  o << "  \"generated_by\": " << json(s.generated_by).dump() << ",\n";
  o << "  \"seed\": " << s.seed << ",\n";
  o << "  \"units\": \"sphere [x, y, z, r] and min_radius in units of the template's projected-area "
       "diameter at rest d_a (scale by the particle's d_a); class edges and the minimum sphere radius "
       "in um\",\n";
  o << "  \"frame\": \"at rest: the pose of lowest centre of mass on a horizontal plane, z up, centre "
       "of mass of the union at the origin, long horizontal axis along x\",\n";
  o << "  \"derived\": \"dv_over_da = volume-equivalent diameter of the union / d_a; aspect_ratio = "
       "longest / shortest extent along the principal axes of inertia\",\n";
  o << "  \"class_edges_um\": " << json(edges_um).dump() << ",\n";
  o << "  \"min_sphere_radius_um\": " << json(round_to(s.min_sphere_radius * 1e6, 1e9)).dump() << ",\n";
  o << "  \"templates\": [\n";
  bool first = true;
  for (const auto& cls : s.classes)
    for (const auto& t : cls) {
      nlohmann::ordered_json j;
      j["class"] = t.cls;
      j["index"] = t.index;
      j["kind"] = t.kind;
      j["sphere_count"] = t.spheres.size();
      j["dv_over_da"] = round_to(t.dv_over_da, 1e9);
      j["aspect_ratio"] = round_to(t.aspect_ratio, 1e9);
      j["min_radius"] = t.min_radius;
      nlohmann::ordered_json sp = nlohmann::ordered_json::array();
      for (const auto& x : t.spheres) sp.push_back({x.centre.x, x.centre.y, x.centre.z, x.radius});
      j["spheres"] = sp;
      o << (first ? "" : ",\n") << "    " << j.dump();
      first = false;
    }
  o << "\n  ]\n}\n";
  return o.str();
}

ShapeSet load_shapes(const std::string& path) {
  const Reader rd{path};
  std::ifstream f(path, std::ios::binary);
  if (!f) rd.fail("cannot open the shape file");
  std::stringstream buf;
  buf << f.rdbuf();
  json j;
  try {
    j = json::parse(buf.str());
  } catch (const json::parse_error& e) {
    rd.fail(std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) rd.fail("top level must be an object");
  if (rd.string(rd.key(j, "format", ""), "format") != kFormat)
    rd.fail(std::string("format must be \"") + kFormat + "\"");
  ShapeSet s;
  const json& seed = rd.key(j, "seed", "");
  if (!seed.is_number_unsigned()) rd.fail("seed must be a non-negative integer");
  s.seed = seed.get<uint64_t>();
  s.generated_by = rd.string(rd.key(j, "generated_by", ""), "generated_by");
  const json& edges = rd.key(j, "class_edges_um", "");
  if (!edges.is_array() || edges.size() < 2) rd.fail("class_edges_um must be an array of >= 2 numbers");
  for (size_t k = 0; k < edges.size(); ++k) {
    const double e = rd.number(edges[k], "class_edges_um[" + std::to_string(k) + "]") / 1e6;
    if (!(e > 0) || (k > 0 && !(e > s.class_edges.back())))
      rd.fail("class_edges_um must be positive and increasing");
    s.class_edges.push_back(e);
  }
  s.min_sphere_radius = rd.number(rd.key(j, "min_sphere_radius_um", ""), "min_sphere_radius_um") / 1e6;
  const int n_classes = static_cast<int>(s.class_edges.size()) - 1;
  s.classes.assign(n_classes, {});
  const json& list = rd.key(j, "templates", "");
  if (!list.is_array()) rd.fail("templates must be an array");
  std::vector<ShapeTemplate> all;
  for (size_t n = 0; n < list.size(); ++n) {
    const json& tj = list[n];
    std::string where = "templates[" + std::to_string(n) + "]";
    ShapeTemplate t;
    t.cls = static_cast<int>(rd.integer(rd.key(tj, "class", where), where + ".class"));
    t.index = static_cast<int>(rd.integer(rd.key(tj, "index", where), where + ".index"));
    if (t.cls < 0 || t.cls >= n_classes)
      rd.fail(where + ".class " + std::to_string(t.cls) + " is not in 0.." + std::to_string(n_classes - 1));
    where += " (class " + std::to_string(t.cls) + " index " + std::to_string(t.index) + ")";
    t.kind = rd.string(rd.key(tj, "kind", where), where + ".kind");
    const json& sp = rd.key(tj, "spheres", where);
    if (!sp.is_array() || sp.empty()) rd.fail(where + ".spheres must be a non-empty array");
    for (size_t k = 0; k < sp.size(); ++k) {
      const std::string w = where + ".spheres[" + std::to_string(k) + "]";
      if (!sp[k].is_array() || sp[k].size() != 4) rd.fail(w + " must be [x, y, z, r]");
      const double x = rd.number(sp[k][0], w), y = rd.number(sp[k][1], w), z = rd.number(sp[k][2], w),
                   r = rd.number(sp[k][3], w);
      if (!(r > 0)) rd.fail(w + ": radius must be > 0");
      t.spheres.push_back({{x, y, z}, r});
    }
    if (rd.integer(rd.key(tj, "sphere_count", where), where + ".sphere_count") !=
        static_cast<long long>(t.spheres.size()))
      rd.fail(where + ": sphere_count does not match the number of spheres");
    const double dv = rd.number(rd.key(tj, "dv_over_da", where), where + ".dv_over_da");
    const double ar = rd.number(rd.key(tj, "aspect_ratio", where), where + ".aspect_ratio");
    const double rmin = rd.number(rd.key(tj, "min_radius", where), where + ".min_radius");
    derive(t);
    const double da_rest = projected_area_diameter(t.spheres);
    const double da_z = std::sqrt(4.0 * projected_area(t.spheres) / std::numbers::pi);
    if (std::fabs(da_rest - 1) > 0.01 || std::fabs(da_z - 1) > 0.01)
      rd.fail(where + ": not a unit template at rest (d_a from above " + std::to_string(da_z) +
              ", at rest " + std::to_string(da_rest) + ", must be 1 within 1 %)");
    if (std::fabs(dv - t.dv_over_da) > 1e-6 || std::fabs(ar - t.aspect_ratio) > 1e-6 ||
        std::fabs(rmin - t.min_radius) > 1e-9)
      rd.fail(where + ": dv_over_da / aspect_ratio / min_radius do not match its spheres (computed " +
              std::to_string(t.dv_over_da) + " / " + std::to_string(t.aspect_ratio) + " / " +
              std::to_string(t.min_radius) + "); regenerate with: " + s.generated_by);
    all.push_back(std::move(t));
  }
  for (const auto& t : all) {
    auto& c = s.classes[t.cls];
    if (t.index < 0) rd.fail("class " + std::to_string(t.cls) + ": negative index");
    if (static_cast<int>(c.size()) <= t.index) c.resize(t.index + 1, ShapeTemplate{-1, -1, {}, {}, 0, 0, 0});
    if (c[t.index].cls != -1)
      rd.fail("class " + std::to_string(t.cls) + " index " + std::to_string(t.index) + " appears twice");
    c[t.index] = t;
  }
  for (int c = 0; c < n_classes; ++c) {
    if (s.classes[c].empty()) rd.fail("class " + std::to_string(c) + " has no template");
    for (size_t i = 0; i < s.classes[c].size(); ++i)
      if (s.classes[c][i].cls == -1)
        rd.fail("class " + std::to_string(c) + ": index " + std::to_string(i) + " is missing");
  }
  return s;
}

std::vector<SphereSpec> scaled_spheres(const ShapeSet& s, int cls, int index, double d_a_m) {
  std::vector<SphereSpec> out = get(s, cls, index).spheres;
  for (auto& sp : out) {
    sp.centre *= d_a_m;
    sp.radius *= d_a_m;
  }
  return out;
}

std::vector<SphereSpec> volume_equivalent_sphere(const ShapeSet& s, int cls, int index, double d_a_m) {
  return {SphereSpec{Vec3{}, 0.5 * get(s, cls, index).dv_over_da * d_a_m}};
}

ClumpTemplate scale_template(const ClumpTemplate& unit, double f) {
  ClumpTemplate t = unit;
  for (auto& c : t.centres) c *= f;
  for (auto& r : t.radii) r *= f;
  t.volume *= f * f * f;
  t.inertia_per_density *= f * f * f * f * f;
  t.com_in_input *= f;
  t.bounding_radius *= f;
  t.d_a *= f;
  return t;
}

}  // namespace spreadlab::powder
