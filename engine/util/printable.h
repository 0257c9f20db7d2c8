// Text from a user's file quoted in a one-line error message: control characters (newlines,
// NUL, escape sequences) shown as \xNN and long text cut, so a message stays one readable line.
#pragma once
#include <cstdio>
#include <string>
#include <string_view>

namespace spreadlab {

inline std::string printable(std::string_view s, size_t max_chars = 80) {
  std::string o;
  for (size_t i = 0; i < s.size(); ++i) {
    if (o.size() >= max_chars) {
      o += "...";
      break;
    }
    const unsigned char u = static_cast<unsigned char>(s[i]);
    if (u < 0x20 || u == 0x7f) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\x%02X", u);
      o += esc;
    } else {
      o += s[i];
    }
  }
  return o;
}

}  // namespace spreadlab
