// Checks of a generated header's text shared by the URDF harnesses (header_checks.hpp).
#include "header_checks.hpp"

#include <string>
#include <string_view>
#include <vector>

#include "generator_directives.hpp"
#include "harnesses.hpp"

namespace fopid::fuzz {
namespace {

bool is_comment_line(std::string_view line) {
  const std::size_t first = line.find_first_not_of(' ');
  return first != std::string_view::npos && line.substr(first, 2) == "//";
}

// Bytes that never occur in generated code: a name holding one must never appear raw.
bool dangerous(unsigned char c) {
  return c < 0x20 || c >= 0x7f || c == '"' || c == '\\' || c == '\'' || c == '#' || c == '?' ||
         c == '`' || c == '$' || c == '@';
}

// Decodes the kJointNames initialiser {"a", "b\040c"} (plain bytes and three-digit octal
// escapes only, as the generator writes it).
std::vector<std::string> decode_joint_names(const char* harness, std::string_view line) {
  const auto fail = [harness](const std::string& what) { invariant_broken(harness, what); };
  std::vector<std::string> names;
  std::size_t i = line.find('{');
  if (i == std::string_view::npos) fail("kJointNames has no initialiser");
  for (++i; i < line.size() && line[i] != '}';) {
    if (line[i] == ',' || line[i] == ' ') {
      ++i;
      continue;
    }
    if (line[i] != '"') fail("kJointNames: unexpected byte outside a literal");
    std::string name;
    for (++i; i < line.size() && line[i] != '"'; ++i) {
      const char c = line[i];
      if (c == '\\') {
        if (i + 3 >= line.size()) fail("kJointNames: short escape");
        int value = 0;
        for (int k = 1; k <= 3; ++k) {
          const char d = line[i + k];
          if (d < '0' || d > '7') fail("kJointNames: escape is not three octal digits");
          value = value * 8 + (d - '0');
        }
        if (value > 255) fail("kJointNames: escape above 255");
        name += static_cast<char>(value);
        i += 3;
      } else {
        const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                           (c >= '0' && c <= '9') || c == '_' || c == ' ' || c == '.' || c == '-';
        if (!plain) fail("kJointNames: unescaped byte in a literal");
        name += c;
      }
    }
    if (i >= line.size()) fail("kJointNames: unterminated literal");
    ++i;  // closing quote
    names.push_back(std::move(name));
  }
  return names;
}

}  // namespace

void check_header(const char* harness, const rdyn::Chain& chain, const std::string& text) {
  const auto fail = [harness](const std::string& what) { invariant_broken(harness, what); };
  if (text.empty() || text.back() != '\n') fail("header does not end in a newline");
  for (const char* bad : {"*/", "/*", "??", "\r"}) {
    if (text.find(bad) != std::string::npos) fail(std::string("header contains ") + bad);
  }
  bool saw_names = false;
  std::string_view rest = text;
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    const std::string_view line = rest.substr(0, end);
    rest.remove_prefix(end + 1);
    if (!line.empty() && line.back() == '\\') fail("a line ends in a backslash");
    if (!line.empty() && line.front() == '#' && !generator_directive(line)) {
      fail("unexpected preprocessor line: " + std::string(line));
    }
    if (!is_comment_line(line)) {
      for (const char c : line) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u >= 0x7f) fail("control or non-ASCII byte outside a comment");
      }
    }
    constexpr std::string_view kNames = "inline constexpr const char* kJointNames[kDof] = ";
    if (line.substr(0, kNames.size()) == kNames) {
      if (saw_names) fail("kJointNames twice");
      saw_names = true;
      std::vector<std::string> expected;
      for (const rdyn::Joint& j : chain.joints) expected.push_back(j.name);
      if (decode_joint_names(harness, line) != expected) fail("kJointNames does not round-trip");
    }
  }
  if (!saw_names) fail("no kJointNames line");

  // Names taken from the URDF appear only escaped.
  std::vector<const std::string*> names = {&chain.root_link, &chain.tip_link};
  for (const rdyn::Joint& j : chain.joints) {
    names.insert(names.end(), {&j.name, &j.parent_link, &j.child_link});
  }
  for (const std::string* name : names) {
    bool has_dangerous = false;
    for (const char c : *name) has_dangerous |= dangerous(static_cast<unsigned char>(c));
    if (has_dangerous && text.find(*name) != std::string::npos) {
      // Non-ASCII runs of the generator's own comments (q̈, m/s²) may coincide with a name
      // made only of such bytes; control bytes and ASCII punctuation never may.
      bool only_high = true;
      for (const char c : *name) only_high &= static_cast<unsigned char>(c) >= 0x80;
      if (!only_high) fail("a URDF name appears raw in the header");
    }
  }
}

bool parse_chain_options(std::string_view line, rdyn::ChainOptions& options) {
  int tokens = 0;
  while (!line.empty()) {
    const std::size_t end = line.find(';');
    const std::string_view token = line.substr(0, end);
    line = end == std::string_view::npos ? std::string_view{} : line.substr(end + 1);
    if (token.empty()) continue;
    if (++tokens > kMaxOptionTokens) return false;
    if (token == "allow") {
      options.allow_nonphysical_inertia = true;
    } else if (token.substr(0, 5) == "lock ") {
      rdyn::add_lock(options, std::string(token.substr(5)));  // may throw ModelError
    } else if (token.substr(0, 5) == "root ") {
      options.root = std::string(token.substr(5));
    } else if (token.substr(0, 4) == "tip ") {
      options.tip = std::string(token.substr(4));
    } else {
      return false;
    }
  }
  return true;
}

bool parse_options_input(const std::uint8_t* data, std::size_t size, std::string& urdf,
                         rdyn::ChainOptions& options, rdyn::Chain& chain) {
  if (size > kMaxUrdfInput) return false;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t newline = input.find('\n');
  if (newline == std::string::npos) return false;
  urdf = input.substr(newline + 1);
  try {
    if (!parse_chain_options(std::string_view(input).substr(0, newline), options)) return false;
    chain = rdyn::parse_chain(urdf, "fuzz.urdf", options);
  } catch (const rdyn::ModelError&) {
    return false;  // a clear refusal
  }
  return true;
}

}  // namespace fopid::fuzz
