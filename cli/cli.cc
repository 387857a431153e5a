#include "cli/cli.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <filesystem>
#include <system_error>
#include <utility>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/sim/map_generator.h"
#include "cli/tool_main.h"

namespace ariadne::cli {
namespace {

std::string Quoted(const std::string& text) { return "'" + text + "'"; }

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// All of `text` as an unsigned decimal integer, or false with a message.
bool ParseDecimal(const std::string& text, uint64_t* value, std::string* error) {
  if (text.empty() ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    *error = Quoted(text) + " is not a non-negative integer";
    return false;
  }
  if (std::from_chars(text.data(), text.data() + text.size(), *value).ec != std::errc()) {
    *error = Quoted(text) + " is out of range for a 64-bit integer";
    return false;
  }
  return true;
}

// A CLI11 validator from a function that returns an error message, or an
// empty string when `text` is acceptable (and may rewrite it).
template <typename Check>
CLI::Validator MakeValidator(const char* name, Check check) {
  return CLI::Validator([check](std::string& text) { return check(text); }, "", name);
}

}  // namespace

void SetUpApp(CLI::App& app, RepeatedOption repeated) {
  app.set_help_flag("-h,--help")->disable_flag_override();
  app.option_defaults()->multi_option_policy(repeated == RepeatedOption::kLastWins
                                                 ? CLI::MultiOptionPolicy::TakeLast
                                                 : CLI::MultiOptionPolicy::Throw);
}

bool ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success&) {  // -h or --help.
    return false;
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  return true;
}

CLI::Validator Decimal() {
  return MakeValidator("DECIMAL", [](std::string& text) {
    uint64_t value = 0;
    std::string error;
    if (!ParseDecimal(text, &value, &error)) return error;
    text = std::to_string(value);
    return std::string();
  });
}

CLI::Option* AddSeedOption(CLI::App& app, const std::string& name, uint64_t* seed) {
  return app.add_option(name, *seed)->transform(Decimal());
}

CLI::Option* AddIntOption(CLI::App& app, const std::string& name, int* value, int min, int max) {
  return app.add_option(name, *value)->transform(Decimal())->check(CLI::Range(min, max));
}

CLI::Option* AddIntOption(CLI::App& app, const std::string& name, std::optional<int>* value,
                          int min, int max) {
  return app.add_option(name, *value)->transform(Decimal())->check(CLI::Range(min, max));
}

CLI::Validator FiniteRange(double min, double max) {
  const std::string range = " not in range " + std::to_string(min) + " to " + std::to_string(max);
  return MakeValidator("FINITE", [min, max, range](const std::string& text) {
    double value = 0.0;
    if (!CLI::detail::lexical_cast(text, value)) return Quoted(text) + " is not a number";
    // Written so that NaN fails too.
    return value >= min && value <= max ? std::string() : "Value " + text + range;
  });
}

CLI::Option* AddDoubleOption(CLI::App& app, const std::string& name, double* value, double min,
                             double max) {
  return app.add_option(name, *value)->check(FiniteRange(min, max));
}

CLI::Option* AddIndexListOption(CLI::App& app, const std::string& name,
                                std::optional<std::vector<int>>* list) {
  const auto parse = [name, list](const std::string& text) {
    std::vector<int> values;
    size_t begin = 0;
    for (int position = 1;; ++position) {
      const size_t comma = std::min(text.find(',', begin), text.size());
      size_t first = begin;
      size_t last = comma;
      while (first < last && IsBlank(text[first])) ++first;
      while (last > first && IsBlank(text[last - 1])) --last;
      const std::string item = text.substr(first, last - first);
      const std::string where = "item " + std::to_string(position);
      if (item.empty()) {
        const bool last_item = comma == text.size();
        std::string what = where + " is empty";
        if (position == 1 && last_item) {
          what = "the list is empty";
        } else if (last_item) {
          what += " (trailing comma)";
        }
        throw CLI::ValidationError(name, what);
      }
      uint64_t value = 0;
      std::string error;
      if (!ParseDecimal(item, &value, &error)) {
        throw CLI::ValidationError(
            name, where + " (" + Quoted(item) + ") is not a node index (digits only)");
      }
      if (value > uint64_t(INT_MAX)) {
        throw CLI::ValidationError(name, where + " (" + Quoted(item) + ") is too large (at most " +
                                             std::to_string(INT_MAX) + ")");
      }
      values.push_back(int(value));
      if (comma == text.size()) break;
      begin = comma + 1;
    }
    *list = std::move(values);
  };
  return app.add_option_function<std::string>(name, parse);
}

std::string NotAPlanner(const std::string& name) {
  std::string list;
  for (const std::string& known : baselines::AllPlannerNames())
    list += (list.empty() ? "" : ", ") + known;
  return Quoted(name) + " is not a planner (" + list + ")";
}

CLI::Validator PlannerName() {
  return MakeValidator("PLANNER", [](const std::string& name) {
    const std::vector<std::string> names = baselines::AllPlannerNames();
    return std::find(names.begin(), names.end(), name) != names.end() ? std::string()
                                                                      : NotAPlanner(name);
  });
}

CLI::Validator MapLevelName() {
  return MakeValidator("LEVEL", [](const std::string& text) {
    sim::MapLevel level;
    return sim::ParseMapLevel(text, &level) ? std::string()
                                            : Quoted(text) + " is not easy, medium or complex";
  });
}

CLI::Validator NonEmpty() {
  return MakeValidator("NONEMPTY", [](const std::string& text) {
    return text.empty() ? std::string("needs a value") : std::string();
  });
}

}  // namespace ariadne::cli
