// See fopid/json.hpp.
#include "fopid/json.hpp"

#include <cmath>
#include <cstdio>

namespace fopid::json {

std::string number(double v, int digits) {
  if (!std::isfinite(v)) return "null";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += b;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

namespace {

template <class Range, class Format>
std::string join(const Range& r, Format format) {
  std::string s = "[";
  bool first = true;
  for (const auto& x : r) {
    if (!first) s += ", ";
    first = false;
    s += format(x);
  }
  return s + "]";
}

}  // namespace

std::string array(const JointVector& v) {
  return array(std::vector<double>(v.data(), v.data() + v.size()));
}

std::string array(const std::vector<double>& v) {
  return join(v, [](double x) { return number(x); });
}

std::string array(const std::vector<bool>& v) {
  return join(v, [](bool x) { return std::string(x ? "true" : "false"); });
}

std::string array(const std::vector<std::string>& v) {
  return join(v, [](const std::string& x) { return quoted(x); });
}

Object& Object::raw(const std::string& key, const std::string& value) {
  std::string item(indent_ + 2, ' ');
  item += quoted(key);
  item += ": ";
  item += value;
  items_.push_back(std::move(item));
  return *this;
}

std::string Object::text() const {
  std::string s = "{\n";
  for (std::size_t i = 0; i < items_.size(); ++i)
    s += items_[i] + (i + 1 < items_.size() ? ",\n" : "\n");
  return s + std::string(indent_, ' ') + "}";
}

}  // namespace fopid::json
