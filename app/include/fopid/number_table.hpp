// A table of numbers in CSV text, as `fopid evaluate` reads its candidates: the first line that
// is neither blank nor a `#` comment is the header, exactly the expected column names joined by
// commas; every later such line is one row of as many numbers. Spaces and tabs around a field
// and a trailing CR are ignored; a number is what std::from_chars reads whole (decimal or
// exponent form, `inf`, `nan`), so the text of a double written as its shortest round-trip form
// (fopid/json.hpp) reads back to the same bits.
//
// Usage
//   const auto rows = fopid::parse_number_table(text, "c.csv", {"kp", "ki", "kd"});
//   rows[i].line, rows[i].values
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace fopid {

struct NumberRow {
  int line = 0;                // 1-based line of the text
  std::vector<double> values;  // one per column, in the header's order
};

// Throws std::invalid_argument naming `source` and the line: "SOURCE:LINE: expected the header
// a,b,c, got '...'", "SOURCE:LINE: expected 3 values (a,b,c), got 2", "SOURCE:LINE: b: 'x' is
// not a number", or "SOURCE: empty; expected the header a,b,c" (no header at all). A header
// and no rows gives an empty table. Quoted text in a message is cut at 40 characters and its
// control and non-ASCII bytes shown as '?'.
std::vector<NumberRow> parse_number_table(std::string_view text, const std::string& source,
                                          const std::vector<std::string>& columns);

}  // namespace fopid
