#pragma once
// Logging goes through spdlog's default logger so every module and the server share one sink
// configuration. Library code only logs; the CLI and the server choose level and destination.
#include <string_view>

namespace livgo {

enum class LogLevel { trace, debug, info, warn, error, off };

// Parses "trace|debug|info|warn|error|off"; throws livgo::Error on anything else.
LogLevel parse_log_level(std::string_view text);

// Sends log lines to stderr, with colour when stderr is a terminal.
void setup_logging(LogLevel level);

}  // namespace livgo
