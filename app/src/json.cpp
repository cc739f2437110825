// See fopid/json.hpp.
#include "fopid/json.hpp"

#include <charconv>

namespace fopid::json {

Json array(const JointVector& v) {
  Json a = Json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

Json dynamics_record(const RobotDynamics& dynamics) {
  const DynamicsInfo& info = dynamics.info();
  Json d;
  d["source"] = info.code_source;
  d["header_sha256"] = info.header_sha256.empty() ? Json(nullptr) : Json(info.header_sha256);
  return d;
}

std::string dump(const Json& j) {
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

std::string shortest(double v) {
  char buffer[32];  // the longest shortest form is 24 characters ("-2.2250738585072014e-308")
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc() ? std::string(buffer, end) : std::string("nan");
}

}  // namespace fopid::json
