// Minimal JSON text writers shared by the `fopid` subcommands (summary.json, result.json,
// the paper's results.json): numbers with a fixed number of significant digits (non-finite
// values become null), escaped strings, arrays, and an object builder that keeps keys in
// insertion order with two-space indentation.
//
// Usage
//   fopid::json::Object(0).num("itae", 1.5).str("name", "paper").raw("q", json::array(v)).text()
//   -> "{\n  \"itae\": 1.5,\n  \"name\": \"paper\",\n  \"q\": [...]\n}"
#pragma once

#include <string>
#include <vector>

#include "fopid/dynamics.hpp"

namespace fopid::json {

// %.{digits}g, or "null" when not finite (JSON has no NaN or infinity).
std::string number(double v, int digits = 12);
// "text" with ", \ and control characters escaped.
std::string quoted(const std::string& text);

std::string array(const JointVector& v);
std::string array(const std::vector<double>& v);
std::string array(const std::vector<bool>& v);
std::string array(const std::vector<std::string>& v);

class Object {
 public:
  explicit Object(int indent = 0) : indent_(indent) {}
  Object& raw(const std::string& key, const std::string& value);  // value is JSON text
  Object& num(const std::string& key, double v) { return raw(key, number(v)); }
  Object& str(const std::string& key, const std::string& v) { return raw(key, quoted(v)); }
  Object& boolean(const std::string& key, bool v) { return raw(key, v ? "true" : "false"); }
  std::string text() const;
  int indent() const { return indent_; }

 private:
  int indent_;
  std::vector<std::string> items_;
};

}  // namespace fopid::json
