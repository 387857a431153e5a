// The outer frame of every ariadne command-line tool: bad command lines and
// failures become a message and an exit status, never an escaping exception.
#ifndef ARIADNE_CLI_TOOL_MAIN_H_
#define ARIADNE_CLI_TOOL_MAIN_H_

#include <cstdio>
#include <exception>
#include <stdexcept>

namespace ariadne::cli {

// A bad command line: ToolMain() prints it with the usage and exits with 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Returns `body()`, the tool's exit status. A UsageError prints
// "<tool>: error: <message>" and `usage` on stderr and gives 2; any other
// exception prints its message and gives 1.
template <typename Body>
int ToolMain(const char* tool, const char* usage, Body&& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: error: %s\n\n%s", tool, e.what(), usage);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", tool, e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "%s: error: unknown internal error\n", tool);
    return 1;
  }
}

}  // namespace ariadne::cli

#endif  // ARIADNE_CLI_TOOL_MAIN_H_
