#include "engine/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <toml++/toml.h>

#include "engine/util/errors.h"
#include "engine/util/printable.h"

namespace spreadlab::scene {

namespace {

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Bool: return "a boolean";
    case Kind::Int: return "an integer";
    case Kind::Double: return "a number";
    case Kind::String: return "a string";
    case Kind::DoubleArray: return "an array of numbers";
  }
  return "?";
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string fmt_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // the shortest representation that round-trips; plain decimals for everyday magnitudes
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) {
      s = buf;
      break;
    }
  }
  const double a = std::abs(v);
  if (s.find('e') != std::string::npos && a >= 1e-3 && a < 1e7) {
    for (int dec = 0; dec <= 17; ++dec) {
      std::snprintf(buf, sizeof buf, "%.*f", dec, v);
      if (std::strtod(buf, nullptr) == v) {
        s = buf;
        break;
      }
    }
  }
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a TOML float
  return s;
}

std::string toml_value(const Value& v) {
  struct {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(long long i) const { return std::to_string(i); }
    std::string operator()(double d) const { return fmt_double(d); }
    std::string operator()(const std::string& s) const {
      std::string o = "\"";
      for (char c : s) {
        const unsigned char u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f) {  // control characters must be escaped in a TOML string
          char esc[8];
          std::snprintf(esc, sizeof esc, "\\u%04X", u);
          o += esc;
          continue;
        }
        if (c == '"' || c == '\\') o += '\\';
        o += c;
      }
      return o + "\"";
    }
    std::string operator()(const std::vector<double>& a) const {
      std::string o = "[";
      for (size_t i = 0; i < a.size(); ++i) o += (i ? ", " : "") + fmt_double(a[i]);
      return o + "]";
    }
  } f;
  return std::visit(f, v);
}

// Converts a TOML node to the key's kind, or throws naming where and what.
Value convert(const KeySpec& spec, const toml::node& node, const std::string& where) {
  auto bad = [&](const std::string& what) -> InputError {
    return InputError(where + ": key '" + spec.key + "': " + what);
  };
  auto check_num = [&](double d) {
    if (!std::isfinite(d)) throw bad("must be finite, got " + fmt_double(d));
    if (d < spec.min || d > spec.max)
      throw bad("value " + fmt_double(d) + " out of range [" + fmt_double(spec.min) + ", " +
                fmt_double(spec.max) + "]");
  };
  switch (spec.kind) {
    case Kind::Bool:
      if (auto b = node.value_exact<bool>()) return *b;
      throw bad(std::string("must be ") + kind_name(spec.kind));
    case Kind::Int:
      if (auto i = node.value_exact<int64_t>()) {
        check_num(static_cast<double>(*i));
        return static_cast<long long>(*i);
      }
      throw bad(std::string("must be ") + kind_name(spec.kind));
    case Kind::Double:
      if (node.is_integer() || node.is_floating_point()) {
        const double d = node.is_integer() ? static_cast<double>(*node.value<int64_t>()) : *node.value<double>();
        check_num(d);
        return d;
      }
      throw bad(std::string("must be ") + kind_name(spec.kind));
    case Kind::String:
      if (auto s = node.value_exact<std::string>()) {
        if (!spec.choices.empty() &&
            std::find(spec.choices.begin(), spec.choices.end(), *s) == spec.choices.end()) {
          std::string c;
          for (const auto& x : spec.choices) c += (c.empty() ? "" : ", ") + x;
          throw bad("'" + printable(*s) + "' is not one of: " + c);
        }
        return *s;
      }
      throw bad(std::string("must be ") + kind_name(spec.kind));
    case Kind::DoubleArray: {
      const toml::array* arr = node.as_array();
      if (!arr) throw bad(std::string("must be ") + kind_name(spec.kind));
      std::vector<double> out;
      for (const auto& e : *arr) {
        if (!(e.is_integer() || e.is_floating_point())) throw bad("array elements must be numbers");
        const double d = e.is_integer() ? static_cast<double>(*e.value<int64_t>()) : *e.value<double>();
        check_num(d);
        out.push_back(d);
      }
      if (out.empty()) throw bad("array must not be empty");
      return out;
    }
  }
  throw bad("unsupported kind");
}

void walk(const toml::table& t, const std::string& prefix, const std::string& file,
          std::map<std::string, Value>& values) {
  for (const auto& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const auto& src = node.source();
    const std::string where = file + ":" + std::to_string(src.begin.line);
    if (const toml::table* sub = node.as_table()) {
      bool known_section = false;
      for (const auto& spec : schema())
        if (spec.key.rfind(key + ".", 0) == 0) known_section = true;
      if (!known_section) {
        // The closest section: a misspelt section name is compared with the section names
        // (the whole keys are too far from it), a misspelt "section.key" path with the keys.
        std::string dym;
        if (key.size() <= 200) {
          size_t best = 1000;
          for (const auto& spec : schema()) {
            const std::string sec = spec.key.substr(0, spec.key.rfind('.'));
            const size_t d = edit_distance(key, sec);
            if (d < best) best = d, dym = sec;
          }
          if (best > std::max<size_t>(2, key.size() / 4)) dym.clear();
        }
        throw InputError(where + ": unknown section [" + printable(key) + "]" +
                         (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
      }
      walk(*sub, key, file, values);
      continue;
    }
    const KeySpec* spec = find_key(key);
    if (!spec) {
      const std::string dym = did_you_mean(key);
      throw InputError(where + ": unknown key '" + printable(key) + "'" +
                       (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
    }
    values[key] = convert(*spec, node, where);
  }
}

}  // namespace

std::string did_you_mean(const std::string& key) {
  if (key.size() > 200) return "";  // nothing is close; spares an O(n^2) distance per key
  std::string best;
  size_t bd = 1000;
  for (const auto& s : schema()) {
    const size_t d = edit_distance(key, s.key);
    if (d < bd) {
      bd = d;
      best = s.key;
    }
  }
  return bd <= std::max<size_t>(3, key.size() / 4) ? best : "";
}

Scene::Scene() {
  for (const auto& s : schema()) values_[s.key] = s.def;
}

Scene Scene::parse(const std::string& text, const std::string& origin) {
  Scene sc;
  sc.source_ = origin;
  toml::table t;
  try {
    t = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw InputError(origin + ":" + std::to_string(e.source().begin.line) + ": TOML syntax error: " +
                     printable(e.description(), 200));
  }
  walk(t, "", origin, sc.values_);
  return sc;
}

Scene Scene::load(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot open scene file");
  std::string text;
  char buf[65536];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const bool err = std::ferror(f);
  std::fclose(f);
  if (err) throw InputError(path + ": cannot read scene file");
  return parse(text, path);
}

void Scene::set_value(const std::string& key, const Value& v, const std::string& origin) {
  const KeySpec* spec = find_key(key);
  if (!spec) {
    const std::string dym = did_you_mean(key);
    throw InputError(origin + ": unknown key '" + printable(key) + "'" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
  }
  // route through TOML conversion for the same checks
  const std::string text = "v = " + toml_value(v);
  const toml::table t = toml::parse(text);
  values_[key] = convert(*spec, *t.get("v"), origin);
}

void Scene::set(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  const std::string origin = "--set " + printable(assignment);
  if (eq == std::string::npos || eq == 0)
    throw InputError(origin + ": expected KEY=VALUE");
  const std::string key = assignment.substr(0, eq), val = assignment.substr(eq + 1);
  const KeySpec* spec = find_key(key);
  if (!spec) {
    const std::string dym = did_you_mean(key);
    throw InputError(origin + ": unknown key '" + printable(key) + "'" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
  }
  toml::table t;
  try {
    t = toml::parse("v = " + val);
  } catch (const toml::parse_error&) {
    t = toml::table{};
    t.insert("v", val);  // a bare word: a string
  }
  values_[key] = convert(*spec, *t.get("v"), origin);
}

double Scene::num(const std::string& key) const {
  const Value& v = values_.at(key);
  if (auto* d = std::get_if<double>(&v)) return *d;
  return static_cast<double>(std::get<long long>(v));
}
long long Scene::integer(const std::string& key) const { return std::get<long long>(values_.at(key)); }
bool Scene::flag(const std::string& key) const { return std::get<bool>(values_.at(key)); }
const std::string& Scene::str(const std::string& key) const { return std::get<std::string>(values_.at(key)); }
const std::vector<double>& Scene::array(const std::string& key) const {
  return std::get<std::vector<double>>(values_.at(key));
}

std::string Scene::to_toml(const std::map<std::string, std::vector<std::string>>& derived) const {
  std::ostringstream o;
  o << "# spreadlab scene: every key with its value; defaults filled in.\n";
  std::string section;
  for (const auto& s : schema()) {
    const std::string sec = s.key.substr(0, s.key.find('.'));
    if (sec != section) {
      section = sec;
      o << "\n[" << sec << "]\n";
      auto it = derived.find(sec);
      if (it != derived.end())
        for (const auto& line : it->second) o << "# derived: " << line << "\n";
    }
    o << s.key.substr(s.key.find('.') + 1) << " = " << toml_value(values_.at(s.key)) << "  # " << s.doc << "\n";
  }
  auto it = derived.find("");
  if (it != derived.end()) {
    o << "\n";
    for (const auto& line : it->second) o << "# derived: " << line << "\n";
  }
  return o.str();
}

std::string Scene::hash_of(const std::vector<std::string>& prefixes, const std::string& salt) const {
  uint64_t h = 1469598103934665603ull;
  auto feed = [&h](const std::string& s) {  // FNV-1a
    for (unsigned char c : s) {
      h ^= c;
      h *= 1099511628211ull;
    }
  };
  feed(salt);  // none: the hash of the keys alone, as before the salt
  for (const auto& [k, v] : values_) {
    bool use = false;
    for (const auto& p : prefixes) use |= k.rfind(p, 0) == 0;
    if (const KeySpec* spec = find_key(k); spec && spec->neutral) use = false;
    if (use) feed(k + "=" + toml_value(v) + ";");
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace spreadlab::scene
