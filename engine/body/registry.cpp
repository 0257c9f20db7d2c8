#include "engine/body/body_force.h"

#include "engine/util/errors.h"

namespace spreadlab::body {

namespace {
struct Entry {
  const char* name;
  BodyForceFn fn;
  const char* doc;
};
#define BODY(name, fn, doc) {#name, &kernels::fn, doc},
const Entry kTable[] = {
#include "engine/body/body_forces.def"
};
#undef BODY
}  // namespace

std::vector<std::string> body_force_names() {
  std::vector<std::string> n;
  for (const auto& e : kTable) n.push_back(e.name);
  return n;
}

BodyForce make_body_force(const std::string& name) {
  for (const auto& e : kTable)
    if (name == e.name) return {e.name, e.fn};
  std::string known;
  for (const auto& n : body_force_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("body force '" + name + "': unknown (known: " + known + ")");
}

std::vector<std::string> describe_body_forces() {
  std::vector<std::string> d;
  for (const auto& e : kTable) d.push_back(std::string(e.name) + ": " + e.doc);
  return d;
}

}  // namespace spreadlab::body
