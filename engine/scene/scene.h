// A scene: every key of a scene file, typed, with its default, range and documentation in one
// schema (scene_schema.cpp). Loading validates against the schema (unknown keys, wrong types,
// out-of-range or non-finite values are InputErrors naming the file, line and key, with a
// "did you mean"); --set KEY=VALUE overrides use the same path; writing gives back a complete,
// commented scene.toml with every default filled in.
#pragma once
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace spreadlab::scene {

using Value = std::variant<bool, long long, double, std::string, std::vector<double>>;

enum class Kind { Bool, Int, Double, String, DoubleArray };

struct KeySpec {
  std::string key;            // dotted, e.g. "blade.gap_over_D"
  Kind kind;
  Value def;                  // default
  double min = -1e300, max = 1e300;  // inclusive range for numbers (and array elements)
  std::vector<std::string> choices;  // allowed strings (empty = any)
  std::string doc;            // one-line comment, with the unit
  // A setting that cannot change any result, only the speed (tested bit for bit): left out of
  // every hash (the run caches, the bed cache), so its value shares their entries.
  bool neutral = false;
};

// The schema: all keys, in the order they are written.
const std::vector<KeySpec>& schema();
const KeySpec* find_key(const std::string& key);

class Scene {
 public:
  Scene();  // all defaults
  // Reads a TOML file over the defaults. Throws InputError "FILE:LINE: key 'k': problem".
  static Scene load(const std::string& path);
  // Parses TOML text (for tests and --set); `origin` names the source in messages.
  static Scene parse(const std::string& text, const std::string& origin);
  // Applies "KEY=VALUE" (VALUE in TOML syntax; bare words are taken as strings).
  void set(const std::string& assignment);
  void set_value(const std::string& key, const Value& v, const std::string& origin);

  double num(const std::string& key) const;        // Double or Int keys
  long long integer(const std::string& key) const;
  bool flag(const std::string& key) const;
  const std::string& str(const std::string& key) const;
  const std::vector<double>& array(const std::string& key) const;

  // The complete scene as TOML with a comment per key; `derived` lines are appended as
  // comments under their section header ("section" -> lines).
  std::string to_toml(const std::map<std::string, std::vector<std::string>>& derived = {}) const;
  // A stable hash of the values of the given keys (for caches keyed by parameters).
  // FNV-1a of `salt` (if any) and the keys under the prefixes with their values.
  std::string hash_of(const std::vector<std::string>& key_prefixes, const std::string& salt = "") const;

  const std::string& source() const { return source_; }

 private:
  std::map<std::string, Value> values_;
  std::string source_ = "<defaults>";
};

// Closest known key to a misspelt one (edit distance), or "" if none is close.
std::string did_you_mean(const std::string& key);

}  // namespace spreadlab::scene
