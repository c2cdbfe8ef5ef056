#include "tools/cli/arguments.h"

#include <cmath>

namespace adam::cli {

std::optional<std::string> ParsedArguments::option(const std::string& name) const {
  auto it = options.find(name);
  if (it == options.end()) return std::nullopt;
  return it->second;
}

double ParsedArguments::number(const std::string& name, double fallback) const {
  const auto text = option(name);
  if (!text) return fallback;
  size_t used = 0;
  double value = 0;
  try {
    value = std::stod(*text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text->size() || !std::isfinite(value)) {
    throw UsageError(name + " expects a finite number; found '" + *text + "'");
  }
  return value;
}

ParsedArguments ParseArguments(const std::vector<std::string>& args,
                               const std::set<std::string>& valued,
                               const std::set<std::string>& flags) {
  ParsedArguments parsed;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.size() < 2 || arg[0] != '-') {
      parsed.positional.push_back(arg);
      continue;
    }
    std::string name = arg, value;
    const auto equals = arg.find('=');
    const bool inline_value = equals != std::string::npos;
    if (inline_value) {
      name = arg.substr(0, equals);
      value = arg.substr(equals + 1);
    }
    if (flags.count(name) && !inline_value) {
      parsed.flags.insert(name);
    } else if (valued.count(name)) {
      if (!inline_value) {
        if (i + 1 >= args.size()) throw UsageError(name + " expects a value; found nothing");
        value = args[++i];
      }
      parsed.options[name] = value;
    } else {
      throw UsageError("unknown option '" + name + "'");
    }
  }
  return parsed;
}

}  // namespace adam::cli
