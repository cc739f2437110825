// The JSON of the files the `fopid` subcommands write (summary.json, result.json, the paper's
// results.json), through nlohmann::ordered_json: keys stay in insertion order, two-space
// indentation, doubles printed as the shortest text that reads back to the same bits, NaN and
// ±inf written as null (JSON has neither). Also the same shortest round-trip text of a double
// for the CSV files that are data.
//
// Usage
//   fopid::json::Json j;
//   j["itae"] = 1.5;
//   j["q"] = fopid::json::array(q);                          // JointVector -> [..]
//   rdyn::write_file_atomically(path, fopid::json::dump(j));  // "{\n  \"itae\": 1.5, ...}\n"
//   csv << fopid::json::shortest(x);                          // "0.1", "1e-07", "nan", "-inf"
//
// Targets that include this header link nlohmann_json::nlohmann_json themselves.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "fopid/dynamics.hpp"

namespace fopid::json {

using Json = nlohmann::ordered_json;

Json array(const JointVector& v);

// {"source": "compiled-in" | "jit" | "templated", "header_sha256": hex or null}: which code
// computed the dynamics, for every output file (summary.json, result.json, results.json).
Json dynamics_record(const RobotDynamics& dynamics);

// The file text: two-space indentation and a final newline. Strings that are not valid UTF-8
// (a scenario name, say) get U+FFFD instead of making the write fail.
std::string dump(const Json& j);

// Shortest decimal text that parses back to exactly `v` (std::to_chars); "nan", "inf", "-inf"
// when not finite, which strtod and Python's float() read back.
std::string shortest(double v);

}  // namespace fopid::json
