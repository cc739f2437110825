// Internal to the codegen libraries: console_bridge silenced for one scope.
#pragma once

#include <console_bridge/console.h>

namespace rdyn::detail {

// Sets console_bridge's level to NONE (it then formats and prints nothing) and restores the
// previous level when the scope ends, however it ends. The level is process-wide: not
// thread-safe, like every use of console_bridge here (rdyn/urdf_chain.hpp).
class QuietConsole {
 public:
  QuietConsole() : level_(console_bridge::getLogLevel()) {
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  }
  ~QuietConsole() { console_bridge::setLogLevel(level_); }
  QuietConsole(const QuietConsole&) = delete;
  QuietConsole& operator=(const QuietConsole&) = delete;

 private:
  console_bridge::LogLevel level_;
};

}  // namespace rdyn::detail
