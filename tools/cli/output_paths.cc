#include "tools/cli/output_paths.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "tools/cli/usage_error.h"

namespace adam::cli {
namespace {

namespace fs = std::filesystem;

// Whether `a` and `b` name one file: by identity when both exist, else by their canonical
// paths (the existing part resolved).
bool SameFile(const std::string& a, const std::string& b) {
  std::error_code error;
  if (fs::exists(a, error) && fs::exists(b, error)) return fs::equivalent(a, b, error);
  return fs::weakly_canonical(a, error) == fs::weakly_canonical(b, error);
}

void CheckWritable(const OutputPath& output) {
  const std::string name = "output '" + output.path + "' (" + output.origin + ")";
  std::error_code error;
  if (fs::is_directory(output.path, error)) throw UsageError(name + " is a directory");
  fs::path folder = fs::path(output.path).parent_path();
  if (folder.empty()) folder = ".";
  if (!fs::is_directory(folder, error)) {
    throw UsageError(name + ": its folder '" + folder.string() + "' does not exist");
  }
  if (access(folder.c_str(), W_OK) != 0) {
    throw UsageError(name + ": its folder '" + folder.string() + "' is not writable");
  }
}

}  // namespace

void CheckOutputPaths(const std::vector<OutputPath>& outputs,
                      const std::vector<std::string>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const OutputPath& output = outputs[i];
    for (const std::string& input : inputs) {
      if (SameFile(output.path, input)) {
        throw UsageError("output '" + output.path + "' (" + output.origin + ") is the input '" +
                         input + "'; writing it would destroy the input");
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (SameFile(output.path, outputs[j].path)) {
        throw UsageError("output '" + output.path + "' (" + output.origin + ") is also output '" +
                         outputs[j].path + "' (" + outputs[j].origin +
                         "); one would overwrite the other");
      }
    }
    CheckWritable(output);
  }
}

}  // namespace adam::cli
