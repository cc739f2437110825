// Harness: CSV text -> fopid::parse_number_table with `fopid evaluate`'s columns
// (kp,ki,kd,lambda,mu). Must either refuse with std::invalid_argument naming the source
// ("fuzz.csv:LINE: ..." or "fuzz.csv: ..."), or return rows of five values on increasing lines
// after the header's; the rows written back with the shortest round-trip text of each value
// (fopid/json.hpp) must parse to the same bits (NaN to a NaN).
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fopid/json.hpp"
#include "fopid/number_table.hpp"
#include "harnesses.hpp"

namespace fopid::fuzz {
namespace {

[[noreturn]] void fail(const std::string& what) {
  invariant_broken("number_table", what);
}

bool same_bits(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

int number_table(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxScenarioInput) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::vector<std::string> columns = {"kp", "ki", "kd", "lambda", "mu"};
  std::vector<NumberRow> rows;
  try {
    rows = parse_number_table(text, "fuzz.csv", columns);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind("fuzz.csv:", 0) != 0) fail("a refusal that does not name the source: " + what);
    return 0;
  }
  int previous = 0;
  std::string again = "kp,ki,kd,lambda,mu\n";
  for (const NumberRow& row : rows) {
    if (row.values.size() != columns.size()) fail("a row without five values");
    if (row.line <= previous) fail("rows not on increasing lines");
    previous = row.line;
    for (std::size_t k = 0; k < row.values.size(); ++k) {
      if (k > 0) again.append(",");
      again.append(json::shortest(row.values[k]));
    }
    again.append("\n");
  }
  std::vector<NumberRow> back;
  try {
    back = parse_number_table(again, "again.csv", columns);
  } catch (const std::invalid_argument& e) {
    fail(std::string("the rows written back are refused: ") + e.what());
  }
  if (back.size() != rows.size()) fail("the rows written back give another row count");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (!same_bits(back[i].values[k], rows[i].values[k])) {
        fail("a value does not read back to its bits: " + json::shortest(rows[i].values[k]));
      }
    }
  }
  return 0;
}

}  // namespace fopid::fuzz
