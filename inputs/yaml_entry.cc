#include "inputs/yaml_entry.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <set>
#include <utility>

#include "inputs/input_error.h"

namespace adam {
namespace {

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// Case-insensitive edit distance counting a swap of neighbours as one edit (optimal string
// alignment): "Mass", "stifness" and "cvs" are each one slip from the allowed key.
int EditDistance(const std::string& a_raw, const std::string& b_raw) {
  const std::string a = Lower(a_raw), b = Lower(b_raw);
  std::vector<std::vector<int>> d(a.size() + 1, std::vector<int>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) joined += (joined.empty() ? "" : ", ") + name;
  return joined;
}

std::string ChildKey(const std::string& parent, const std::string& name) {
  return parent.empty() ? name : parent + "." + name;
}

}  // namespace

std::string SuggestName(const std::string& name, const std::vector<std::string>& allowed) {
  std::string best;
  int best_distance = 0;
  for (const std::string& candidate : allowed) {
    // One slip when either name has at most three letters, else two; more is another word.
    const int limit = std::min(name.size(), candidate.size()) <= 3 ? 1 : 2;
    const int distance = EditDistance(name, candidate);
    if (distance <= limit && (best.empty() || distance < best_distance)) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

YamlEntry::YamlEntry(std::string file, YAML::Node node, std::string key)
    : file_(std::move(file)), node_(std::move(node)), key_(std::move(key)) {}

std::string YamlEntry::Position() const {
  const YAML::Mark mark = node_.Mark();
  if (mark.is_null()) return file_;
  return file_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

void YamlEntry::Fail(const std::string& sentence) const {
  throw InputError(Position() + ": " + sentence);
}

void YamlEntry::FailExpected(const std::string& expected) const {
  Fail((key_.empty() ? std::string("the deck") : key_) + " must be " + expected + "; found " +
       Describe());
}

std::string YamlEntry::Describe() const {
  if (!node_.IsDefined() || node_.IsNull()) return "nothing";
  if (node_.IsScalar()) return "'" + node_.Scalar() + "'";
  if (node_.IsSequence()) return "a sequence of " + std::to_string(node_.size()) + " items";
  return "a map";
}

YamlMap YamlEntry::AsMap(std::vector<std::string> allowed_keys) const {
  return YamlMap(*this, std::move(allowed_keys));
}

std::vector<YamlEntry> YamlEntry::AsSequence() const {
  if (!node_.IsSequence()) FailExpected("a sequence");
  std::vector<YamlEntry> items;
  for (size_t i = 0; i < node_.size(); ++i) {
    items.emplace_back(file_, node_[i], key_ + "[" + std::to_string(i) + "]");
  }
  return items;
}

std::string YamlEntry::AsString() const {
  if (!node_.IsScalar() || node_.Scalar().empty()) FailExpected("a non-empty text");
  return node_.Scalar();
}

double YamlEntry::AsDouble() const {
  if (!node_.IsScalar()) FailExpected("a number");
  std::string text = node_.Scalar();
  // YAML spells the non-finite values .nan and .inf; from_chars spells them nan and inf.
  const std::string lower = Lower(text);
  if (lower == ".nan" || lower == ".inf" || lower == "+.inf" || lower == "-.inf") {
    FailExpected("a finite number");
  }
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) {
    FailExpected("a number");
  }
  if (!std::isfinite(value)) FailExpected("a finite number");
  return value;
}

double YamlEntry::AsPositiveDouble() const {
  const double value = AsDouble();
  if (!(value > 0.0)) FailExpected("> 0");
  return value;
}

int YamlEntry::AsInt() const {
  if (!node_.IsScalar()) FailExpected("an integer");
  std::string text = node_.Scalar();
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) {
    FailExpected("an integer");
  }
  return value;
}

bool YamlEntry::AsBool() const {
  if (node_.IsScalar()) {
    const std::string lower = Lower(node_.Scalar());
    if (lower == "true") return true;
    if (lower == "false") return false;
  }
  FailExpected("true or false");
}

std::vector<double> YamlEntry::AsDoubles() const {
  if (!node_.IsSequence()) FailExpected("a sequence of numbers");
  std::vector<double> values;
  for (const YamlEntry& item : AsSequence()) values.push_back(item.AsDouble());
  return values;
}

YamlMap::YamlMap(const YamlEntry& entry, std::vector<std::string> allowed_keys) : entry_(entry) {
  if (!entry.node().IsMap()) entry.FailExpected("a map with keys " + JoinNames(allowed_keys));
  std::set<std::string> seen;
  for (const auto& pair : entry.node()) {
    const YamlEntry key(entry.file(), pair.first, entry.key());
    if (!pair.first.IsScalar()) key.FailExpected("a map with text keys");
    const std::string name = pair.first.Scalar();
    const std::string path = ChildKey(entry.key(), name);
    if (!seen.insert(name).second) key.Fail("duplicated key " + path);
    if (std::find(allowed_keys.begin(), allowed_keys.end(), name) != allowed_keys.end()) {
      continue;
    }
    const std::string suggestion = SuggestName(name, allowed_keys);
    key.Fail("unknown key " + path +
             (suggestion.empty() ? "" : "; did you mean '" + suggestion + "'?") +
             " (allowed here: " + JoinNames(allowed_keys) + ")");
  }
}

bool YamlMap::Has(const std::string& name) const {
  const YAML::Node child = entry_.node()[name];
  return child.IsDefined();
}

std::optional<YamlEntry> YamlMap::Optional(const std::string& name) const {
  if (!Has(name)) return std::nullopt;
  return YamlEntry(entry_.file(), entry_.node()[name], ChildKey(entry_.key(), name));
}

YamlEntry YamlMap::Required(const std::string& name) const {
  std::optional<YamlEntry> child = Optional(name);
  if (!child) {
    entry_.Fail("missing required key " + ChildKey(entry_.key(), name) +
                (entry_.key().empty() ? "" : " in the map " + entry_.key()));
  }
  return *child;
}

}  // namespace adam
