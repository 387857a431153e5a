#include "tools/common/cli_parse.h"

#include <charconv>
#include <climits>
#include <cmath>
#include <system_error>
#include <utility>

namespace ariadne::tools {
namespace {

std::string Quoted(const std::string& text) { return "'" + text + "'"; }

// from_chars over the whole of `text`; `what` names the expected kind.
template <typename T>
bool ParseWhole(const std::string& text, const char* what, T* out, std::string* error) {
  if (text.empty()) {
    *error = std::string("expected ") + what + ", got an empty value";
    return false;
  }
  T value{};
  const char* const end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec == std::errc::result_out_of_range) {
    *error = Quoted(text) + " is out of range for " + what;
    return false;
  }
  if (ec != std::errc() || ptr != end) {
    *error = Quoted(text) + " is not " + what;
    return false;
  }
  *out = value;
  return true;
}

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

}  // namespace

bool ParseInt(const std::string& text, int* out, std::string* error) {
  return ParseWhole(text, "an integer", out, error);
}

bool ParseUint64(const std::string& text, uint64_t* out, std::string* error) {
  // from_chars takes no sign at all for an unsigned type.
  return ParseWhole(text, "a non-negative integer", out, error);
}

bool ParseDouble(const std::string& text, double* out, std::string* error) {
  double value = 0.0;
  if (!ParseWhole(text, "a number", &value, error)) return false;
  if (!std::isfinite(value)) {
    *error = Quoted(text) + " is not a finite number";
    return false;
  }
  *out = value;
  return true;
}

bool ParseActionList(const std::string& text, std::vector<int>* out, std::string* error) {
  std::vector<int> actions;
  size_t begin = 0;
  for (int position = 1;; ++position) {
    size_t comma = text.find(',', begin);
    if (comma == std::string::npos) comma = text.size();
    size_t first = begin;
    size_t last = comma;
    while (first < last && IsBlank(text[first])) ++first;
    while (last > first && IsBlank(text[last - 1])) --last;
    const std::string item = text.substr(first, last - first);
    const std::string where = "item " + std::to_string(position);
    if (item.empty()) {
      if (position == 1 && comma == text.size()) {
        *error = "the action list is empty";
      } else if (comma == text.size()) {
        *error = where + " is empty (trailing comma)";
      } else {
        *error = where + " is empty";
      }
      return false;
    }
    if (item[0] == '-') {
      *error = where + " (" + Quoted(item) + ") is negative; node indices start at 0";
      return false;
    }
    int value = 0;
    const char* const end = item.data() + item.size();
    const auto [ptr, ec] = std::from_chars(item.data(), end, value);
    if (ec == std::errc::result_out_of_range) {
      *error =
          where + " (" + Quoted(item) + ") is too large (at most " + std::to_string(INT_MAX) + ")";
      return false;
    }
    if (ec != std::errc() || ptr != end) {
      *error = where + " (" + Quoted(item) + ") is not a node index (digits only)";
      return false;
    }
    actions.push_back(value);
    if (comma == text.size()) break;
    begin = comma + 1;
  }
  *out = std::move(actions);
  return true;
}

}  // namespace ariadne::tools
