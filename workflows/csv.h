// A field of the CSV tables `impactwall study` and `impactwall ensemble` write (RFC 4180).
#pragma once

#include <string>

namespace iw {

/// The field as written: quoted (inner quotes doubled, newlines as spaces) when it holds a
/// comma, a quote or a newline, as is otherwise.
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c == '\n' ? ' ' : c;
  }
  return q + "\"";
}

}  // namespace iw
