#pragma once
// A YAML node together with its file and its key path ("fits[0].lags[2]"), so that every
// message about it can start with file:line:col and name the key (docs/input-format.md,
// "Errors"). Internal to inputs/: the rest of adam never sees YAML.
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace adam {

class YamlMap;

class YamlEntry {
 public:
  YamlEntry(std::string file, YAML::Node node, std::string key);

  const YAML::Node& node() const { return node_; }
  const std::string& key() const { return key_; }
  const std::string& file() const { return file_; }

  // "file:line:col" (1-based), or "file" when the node has no position.
  std::string Position() const;
  // Throws InputError("<position>: <sentence>").
  [[noreturn]] void Fail(const std::string& sentence) const;
  // Throws InputError("<position>: <key> must be <expected>; found <what is there>").
  [[noreturn]] void FailExpected(const std::string& expected) const;
  // What the node holds, for "found ...": 'text', a sequence of 3 items, a map, nothing.
  std::string Describe() const;

  // Each conversion fails with FailExpected when the node is of another kind.
  YamlMap AsMap(std::vector<std::string> allowed_keys) const;
  std::vector<YamlEntry> AsSequence() const;
  std::string AsString() const;          // a non-empty scalar
  double AsDouble() const;               // a finite number
  double AsPositiveDouble() const;       // a finite number > 0
  int AsInt() const;
  bool AsBool() const;                   // true or false
  std::vector<double> AsDoubles() const; // a sequence of finite numbers

 private:
  std::string file_;
  YAML::Node node_;
  std::string key_;
};

// A map whose keys were checked against the allowed set: unknown keys (with a "did you
// mean" suggestion when one is close) and duplicated keys are errors.
class YamlMap {
 public:
  explicit YamlMap(const YamlEntry& entry, std::vector<std::string> allowed_keys);

  const YamlEntry& entry() const { return entry_; }
  bool Has(const std::string& name) const;
  std::optional<YamlEntry> Optional(const std::string& name) const;
  YamlEntry Required(const std::string& name) const;

 private:
  YamlEntry entry_;
};

// The allowed name closest to `name` if it is close enough to be a typo, else "".
std::string SuggestName(const std::string& name, const std::vector<std::string>& allowed);

}  // namespace adam
