// See fopid/number_table.hpp.
#include "fopid/number_table.hpp"

#include <charconv>
#include <cstddef>
#include <stdexcept>
#include <system_error>

namespace fopid {

namespace {

std::string_view trimmed(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> fields;
  for (;;) {
    const std::size_t comma = line.find(',');
    fields.push_back(trimmed(line.substr(0, comma)));
    if (comma == std::string_view::npos) return fields;
    line.remove_prefix(comma + 1);
  }
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kShown = 40;  // a line of a binary file is not printed whole
  std::string out = "'";
  out.append(s.substr(0, kShown)).append(s.size() > kShown ? "...'" : "'");
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  }
  return out;
}

}  // namespace

std::vector<NumberRow> parse_number_table(std::string_view text, const std::string& source,
                                          const std::vector<std::string>& columns) {
  std::string header;
  for (std::size_t k = 0; k < columns.size(); ++k) header.append(k ? "," : "").append(columns[k]);
  std::vector<NumberRow> rows;
  bool header_seen = false;
  int number = 0;
  while (!text.empty()) {
    ++number;
    const std::size_t end = text.find('\n');
    const std::string_view line = trimmed(text.substr(0, end));
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
    if (line.empty() || line.front() == '#') continue;
    const std::string at = source + ":" + std::to_string(number) + ": ";
    const std::vector<std::string_view> fields = fields_of(line);
    if (!header_seen) {
      std::string got(fields[0]);
      for (std::size_t k = 1; k < fields.size(); ++k) got.append(",").append(fields[k]);
      if (got != header) {
        throw std::invalid_argument(at + "expected the header " + header + ", got " + quoted(line));
      }
      header_seen = true;
      continue;
    }
    if (fields.size() != columns.size()) {
      throw std::invalid_argument(at + "expected " + std::to_string(columns.size()) + " values (" +
                                  header + "), got " + std::to_string(fields.size()));
    }
    NumberRow row;
    row.line = number;
    row.values.resize(columns.size());
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const std::string_view f = fields[k];
      const auto [stop, ec] = std::from_chars(f.data(), f.data() + f.size(), row.values[k]);
      if (f.empty() || ec != std::errc() || stop != f.data() + f.size()) {
        throw std::invalid_argument(at + columns[k] + ": " + quoted(f) + " is not a number");
      }
    }
    rows.push_back(std::move(row));
  }
  if (!header_seen) throw std::invalid_argument(source + ": empty; expected the header " + header);
  return rows;
}

}  // namespace fopid
