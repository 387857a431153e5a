// Strict parsers for command-line values. Each takes the whole text (no
// leading or trailing characters, no sign where none makes sense), stores the
// value only on success, and otherwise returns false with a one-line message
// that quotes the text, so a tool can prefix it with the option's name.
#ifndef ARIADNE_TOOLS_COMMON_CLI_PARSE_H_
#define ARIADNE_TOOLS_COMMON_CLI_PARSE_H_

#include <cstdint>
#include <string>
#include <vector>

namespace ariadne::tools {

// A decimal int, optionally with a leading '-'.
bool ParseInt(const std::string& text, int* out, std::string* error);

// A decimal unsigned 64-bit integer, digits only.
bool ParseUint64(const std::string& text, uint64_t* out, std::string* error);

// A finite decimal floating-point number ("1", "-0.5", "2e-3"); rejects inf and nan.
bool ParseDouble(const std::string& text, double* out, std::string* error);

// A comma-separated list of node indices, e.g. "12,40,7" or "12, 40 ,7": each
// item is a non-negative decimal int; spaces and tabs around an item are
// allowed. Rejects an empty list, empty items (",,", a leading or trailing
// comma), signs, other characters and values above INT_MAX; the message names
// the item by its 1-based position. `out` is replaced only on success.
bool ParseActionList(const std::string& text, std::vector<int>* out, std::string* error);

}  // namespace ariadne::tools

#endif  // ARIADNE_TOOLS_COMMON_CLI_PARSE_H_
