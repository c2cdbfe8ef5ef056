// YamlEntry and SuggestName (inputs/yaml_entry.h): scalar conversions and typo suggestions.
#include "inputs/yaml_entry.h"

#include <functional>

#include <gtest/gtest.h>

#include "inputs/input_error.h"

namespace adam {
namespace {

YamlEntry EntryOf(const std::string& yaml) { return YamlEntry("x.yaml", YAML::Load(yaml), "key"); }

std::string ErrorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

TEST(YamlEntry, ParsesNumbersInYamlSpellings) {
  EXPECT_EQ(EntryOf("1e-8").AsDouble(), 1e-8);
  EXPECT_EQ(EntryOf("+2.5").AsDouble(), 2.5);
  EXPECT_EQ(EntryOf("-0.125").AsDouble(), -0.125);
  EXPECT_EQ(EntryOf("0.1").AsDouble(), 0.1);  // correctly rounded, as strtod
  EXPECT_EQ(EntryOf("42").AsInt(), 42);
  EXPECT_TRUE(EntryOf("True").AsBool());
  EXPECT_FALSE(EntryOf("false").AsBool());
}

TEST(YamlEntry, RejectsWhatIsNotAFiniteNumber) {
  EXPECT_EQ(ErrorOf([] { EntryOf("1.5x").AsDouble(); }),
            "x.yaml:1:1: key must be a number; found '1.5x'");
  EXPECT_EQ(ErrorOf([] { EntryOf(".NaN").AsDouble(); }),
            "x.yaml:1:1: key must be a finite number; found '.NaN'");
  EXPECT_EQ(ErrorOf([] { EntryOf("1e999").AsDouble(); }),
            "x.yaml:1:1: key must be a number; found '1e999'");
  EXPECT_EQ(ErrorOf([] { EntryOf("3.0").AsInt(); }),
            "x.yaml:1:1: key must be an integer; found '3.0'");
  EXPECT_EQ(ErrorOf([] { EntryOf("yes").AsBool(); }),
            "x.yaml:1:1: key must be true or false; found 'yes'");
  EXPECT_EQ(ErrorOf([] { EntryOf("[1, 2]").AsDouble(); }),
            "x.yaml:1:1: key must be a number; found a sequence of 2 items");
  // An empty value has no position of its own; yaml-cpp gives that of its key.
  EXPECT_EQ(ErrorOf([] { EntryOf("a: 1\nb: ").AsMap({"a", "b"}).Required("b").AsDouble(); }),
            "x.yaml:2:1: key.b must be a number; found nothing");
}

TEST(YamlEntry, ItemsCarryTheirIndexAndPosition) {
  const std::vector<YamlEntry> items = EntryOf("[1, [2, 3]]").AsSequence();
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[1].key(), "key[1]");
  EXPECT_EQ(items[1].Position(), "x.yaml:1:5");
  EXPECT_EQ(items[1].AsSequence()[1].key(), "key[1][1]");
}

TEST(SuggestName, SuggestsCloseKeysOnly) {
  const std::vector<std::string> keys = {"mass", "stiffness", "damping", "csv", "fits"};
  EXPECT_EQ(SuggestName("stifness", keys), "stiffness");  // one deletion
  EXPECT_EQ(SuggestName("Mass", keys), "mass");           // case only
  EXPECT_EQ(SuggestName("cvs", keys), "csv");             // one transposition
  EXPECT_EQ(SuggestName("dampign", keys), "damping");
  EXPECT_EQ(SuggestName("fcs", keys), "");                // two edits in a short name
  EXPECT_EQ(SuggestName("velocity", keys), "");
}

}  // namespace
}  // namespace adam
