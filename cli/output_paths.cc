#include "cli/output_paths.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "cli/tool_main.h"

namespace ariadne::cli {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Refuse(const std::string& option, const std::string& path,
                         const std::string& why) {
  throw UsageError(option + ": cannot write " + path + ": " + why);
}

bool Writable(const fs::path& path) { return ::access(path.c_str(), W_OK) == 0; }

// The folder a file `path` goes into ("." for a bare name).
fs::path FolderOf(const fs::path& path) {
  const fs::path parent = path.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

void CheckFile(const CommandOutput& output) {
  std::error_code ec;
  const fs::path path(output.path);
  const fs::path folder = FolderOf(path);
  if (!fs::exists(folder, ec)) Refuse(output.option, output.path, "no folder " + folder.string());
  if (!fs::is_directory(folder, ec)) {
    Refuse(output.option, output.path, folder.string() + " is not a folder");
  }
  if (!Writable(folder)) {
    Refuse(output.option, output.path, "folder " + folder.string() + " is read-only");
  }
  if (!fs::exists(path, ec)) return;
  if (!fs::is_regular_file(path, ec)) Refuse(output.option, output.path, "not a regular file");
  if (!Writable(path)) Refuse(output.option, output.path, "the file is read-only");
}

void CheckFolder(const CommandOutput& output) {
  std::error_code ec;
  fs::path existing = fs::absolute(output.path, ec);
  while (!existing.empty() && !fs::exists(existing, ec)) {
    if (existing == existing.parent_path()) break;
    existing = existing.parent_path();
  }
  if (!fs::is_directory(existing, ec)) {
    Refuse(output.option, output.path, existing.string() + " is not a folder");
  }
  if (!Writable(existing)) {
    Refuse(output.option, output.path, "folder " + existing.string() + " is read-only");
  }
}

// `path` absolute, with its existing part's links, "." and ".." resolved
// (weakly_canonical leaves a path of which nothing exists relative).
fs::path Resolved(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  if (ec) return path;
  const fs::path resolved = fs::weakly_canonical(absolute, ec);
  return ec ? absolute.lexically_normal() : resolved;
}

}  // namespace

bool SameFile(const std::string& a, const std::string& b) {
  if (Resolved(a) == Resolved(b)) return true;
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

void CheckOutputPaths(const std::vector<CommandPath>& inputs,
                      const std::vector<CommandOutput>& outputs) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const CommandOutput& out = outputs[i];
    if (out.path.empty()) continue;
    for (size_t j = 0; j < i; ++j) {
      if (!outputs[j].path.empty() && SameFile(out.path, outputs[j].path)) {
        throw UsageError(outputs[j].option + " and " + out.option + " name the same file " +
                         out.path);
      }
    }
    for (const CommandPath& in : inputs) {
      if (!in.path.empty() && SameFile(out.path, in.path)) {
        throw UsageError(out.option + " would replace the input " + in.option + " " + in.path);
      }
    }
    if (out.kind == OutputKind::kFile) {
      CheckFile(out);
    } else {
      CheckFolder(out);
    }
  }
}

}  // namespace ariadne::cli
