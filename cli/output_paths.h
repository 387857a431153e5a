// The one check of a tool's output paths, made before any work starts: an
// output that cannot be written, two outputs that are one file, or an
// output that would replace an input is otherwise found only when the work
// is over (an evaluation of hours, then "cannot write").
#ifndef ARIADNE_CLI_OUTPUT_PATHS_H_
#define ARIADNE_CLI_OUTPUT_PATHS_H_

#include <string>
#include <vector>

namespace ariadne::cli {

// A path a command takes, with the option (or argument) that gave it, for
// the messages. An empty path is an option not given and is skipped.
struct CommandPath {
  std::string option;  // "--out", "M.ariadne", ...
  std::string path;
};

// What an output is: one file, or a folder the command writes files into
// (created, with its parents, if missing).
enum class OutputKind { kFile, kFolder };

struct CommandOutput {
  std::string option;
  std::string path;
  OutputKind kind = OutputKind::kFile;
};

// Throws UsageError (exit 2), naming the options, unless every output can be
// written: a file output's folder exists and is writable and the file, if it
// exists, is a writable regular file; a folder output is a writable folder or
// can be created under the nearest folder that exists. Nothing is created,
// and no existing file is opened or truncated. Also throws when two outputs
// name the same file or folder, or an output names an input (compared after
// resolving ".", "..", symbolic links and hard links).
void CheckOutputPaths(const std::vector<CommandPath>& inputs,
                      const std::vector<CommandOutput>& outputs);

// Whether `a` and `b` name one file: the same resolved path, or (both
// existing) the same file by another name, a hard link say.
bool SameFile(const std::string& a, const std::string& b);

}  // namespace ariadne::cli

#endif  // ARIADNE_CLI_OUTPUT_PATHS_H_
