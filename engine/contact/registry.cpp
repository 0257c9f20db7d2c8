#include "engine/contact/registry.h"

#include <cstring>

#include "engine/contact/kernels.h"

#include "engine/util/errors.h"

namespace spreadlab::contact {

// the kernels are declared in kernels.h (from laws.def)

namespace {

template <class Fn>
struct Entry {
  const char* name;
  Fn fn;
  const char* doc;
};
struct ExtraEntry {
  const char* name;
  ExtraFn fn;
  RangeFn range;
  const char* doc;
};

#define NORMAL(name, fn, doc) {#name, &kernels::fn, doc},
#define DAMPING(name, fn, doc)
#define TANGENTIAL(name, fn, doc)
#define ROLLING(name, fn, doc)
#define EXTRA(name, fn, range, doc)
const Entry<NormalFn> kNormal[] = {
#include "engine/contact/laws.def"
};
#undef NORMAL
#define NORMAL(name, fn, doc)
#undef DAMPING
#define DAMPING(name, fn, doc) {#name, &kernels::fn, doc},
const Entry<DampingFn> kDamping[] = {
#include "engine/contact/laws.def"
};
#undef DAMPING
#define DAMPING(name, fn, doc)
#undef TANGENTIAL
#define TANGENTIAL(name, fn, doc) {#name, &kernels::fn, doc},
const Entry<TangentialFn> kTangential[] = {
#include "engine/contact/laws.def"
};
#undef TANGENTIAL
#define TANGENTIAL(name, fn, doc)
#undef ROLLING
#define ROLLING(name, fn, doc) {#name, &kernels::fn, doc},
const Entry<RollingFn> kRolling[] = {
#include "engine/contact/laws.def"
};
#undef ROLLING
#define ROLLING(name, fn, doc)
#undef EXTRA
#define EXTRA(name, fn, range, doc) {#name, &kernels::fn, &kernels::range, doc},
const ExtraEntry kExtra[] = {
#include "engine/contact/laws.def"
};
#undef NORMAL
#undef DAMPING
#undef TANGENTIAL
#undef ROLLING
#undef EXTRA

template <class Table>
std::string list(const Table& t) {
  std::string s;
  for (const auto& e : t) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

template <class Table>
auto find(const Table& t, const std::string& slot, const std::string& name) -> decltype(&t[0]) {
  for (const auto& e : t)
    if (name == e.name) return &e;
  throw InputError("contact." + slot + ": unknown model '" + name + "' (known: " + list(t) + ")");
}

}  // namespace

Law make_law(const LawNames& names) {
  Law law;
  law.normal = find(kNormal, "normal", names.normal)->fn;
  law.damping = find(kDamping, "damping", names.damping)->fn;
  law.tangential = find(kTangential, "tangential", names.tangential)->fn;
  law.rolling = names.rolling == "none" ? nullptr : find(kRolling, "rolling", names.rolling)->fn;
  law.description = names.normal + " + " + names.damping + " + " + names.tangential +
                    " + rolling " + names.rolling;
  for (const auto& x : names.extras) {
    const ExtraEntry* e = find(kExtra, "extras", x);
    law.extras.push_back(e->fn);
    law.ranges.push_back(e->range);
    law.description += " + " + x;
  }
  return law;
}

std::vector<std::string> known_names(const std::string& slot) {
  std::vector<std::string> out;
  auto add = [&](const auto& t) {
    for (const auto& e : t) out.emplace_back(e.name);
  };
  if (slot == "normal") add(kNormal);
  else if (slot == "damping") add(kDamping);
  else if (slot == "tangential") add(kTangential);
  else if (slot == "rolling") add(kRolling);
  else if (slot == "extra" || slot == "extras") add(kExtra);
  return out;
}

std::vector<std::string> describe_all() {
  std::vector<std::string> out;
  auto add = [&](const char* slot, const auto& t) {
    for (const auto& e : t) out.push_back(std::string(slot) + " " + e.name + ": " + e.doc);
  };
  add("normal", kNormal);
  add("damping", kDamping);
  add("tangential", kTangential);
  add("rolling", kRolling);
  add("extra", kExtra);
  return out;
}

}  // namespace spreadlab::contact
