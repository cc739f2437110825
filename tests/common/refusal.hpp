// What a call refuses with: the message of the exception of type E it throws, "<accepted>"
// when it returns, "not the expected exception type: ..." for another exception. For tests of
// bad input, whose expectations are the messages themselves.
#pragma once

#include <exception>
#include <string>

namespace fopid_test {

template <class E, class Call>
std::string refusal_of(const Call& call) {
  try {
    call();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not the expected exception type: ") + e.what();
  }
  return "<accepted>";
}

}  // namespace fopid_test
