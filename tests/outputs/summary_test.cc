#include "outputs/summary.h"

#include <cstdlib>
#include <limits>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/outputs/sample_results.h"

namespace adam {
namespace {

// The object lines of the JSON array, one crossing per line as FormatCrossingsJson writes them.
std::vector<std::string> CrossingLines(const std::string& json) {
  std::vector<std::string> lines;
  const std::regex object(R"(\{"kind"[^}]*\})");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), object);
       it != std::sregex_iterator(); ++it) {
    lines.push_back(it->str());
  }
  return lines;
}

std::vector<std::string> Keys(const std::string& object) {
  std::vector<std::string> keys;
  const std::regex key(R"re("([a-z_]+)": )re");
  for (auto it = std::sregex_iterator(object.begin(), object.end(), key);
       it != std::sregex_iterator(); ++it) {
    keys.push_back((*it)[1]);
  }
  return keys;
}

// The raw text after "key": up to the next comma or brace.
std::string RawValue(const std::string& object, const std::string& key) {
  const std::string marker = "\"" + key + "\": ";
  const std::size_t start = object.find(marker);
  if (start == std::string::npos) return "<missing>";
  const std::size_t begin = start + marker.size();
  return object.substr(begin, object.find_first_of(",}", begin) - begin);
}

TEST(CompareMethods, PairsEachRootLocusCrossingWithNearestPkOfSameKind) {
  const std::vector<Crossing> crossings = sample::MakeCrossings();
  const std::vector<CrossingComparison> dut = CompareMethods(crossings);
  ASSERT_EQ(dut.size(), 2u);
  // Flutter at 218.76 m/s: the p-k flutter crossings are at 218.3915 and 250.125 m/s.
  EXPECT_EQ(dut[0].root_locus, &crossings[0]);
  EXPECT_EQ(dut[0].pk, &crossings[2]);
  EXPECT_DOUBLE_EQ(dut[0].speed_difference_percent, 100.0 * (218.76 - 218.3915) / 218.3915);
  // Divergence is matched with divergence, not with the nearer-in-speed flutter crossings.
  EXPECT_EQ(dut[1].pk, &crossings[4]);
  EXPECT_DOUBLE_EQ(dut[1].speed_difference_percent, 100.0 * (282.9 - 282.8427) / 282.8427);
}

TEST(CompareMethods, LeavesPkNullWhenNoCrossingOfThatKind) {
  std::vector<Crossing> crossings = sample::MakeCrossings();
  crossings.pop_back();  // drop the p-k divergence
  const std::vector<CrossingComparison> dut = CompareMethods(crossings);
  ASSERT_EQ(dut.size(), 2u);
  EXPECT_EQ(dut[1].pk, nullptr);
}

TEST(FormatCrossingTable, ShowsBothMethodsAndUnmatchedPkRows) {
  const std::string dut = FormatCrossingTable(sample::MakeCrossings(), UnitSystem{});
  // The flutter row: root locus 218.7600 m/s at 64.943/2pi = 10.3360 Hz, p-k 218.3915 m/s,
  // difference +0.169 %.
  EXPECT_TRUE(std::regex_search(
      dut, std::regex(R"(flutter +roger +alpha +destabilizing +218\.7600 +10\.3360 +218\.3915 +10\.3289 +\+0\.169)")))
      << dut;
  EXPECT_TRUE(std::regex_search(dut, std::regex(R"(divergence +roger +alpha .* \+0\.020)")))
      << dut;
  // The second p-k flutter crossing matched nothing and still appears, as stabilizing.
  EXPECT_TRUE(std::regex_search(
      dut, std::regex(R"(flutter +- +h/b +stabilizing +- +- +250\.1250 +9\.6289 +-)")))
      << dut;
  EXPECT_NE(dut.find("[m/s]"), std::string::npos);
  EXPECT_NE(dut.find("[Hz]"), std::string::npos);
}

TEST(FormatCrossingTable, SaysSoWhenThereIsNoCrossing) {
  EXPECT_NE(FormatCrossingTable({}, UnitSystem{}).find("no flutter or divergence crossing"),
            std::string::npos);
}

TEST(FormatFitSummary, ReportsWorstErrorAndItsElement) {
  const std::string dut = FormatFitSummary(
      {{"roger", sample::MakeRoger()}, {"pade", sample::MakePade(0.0, 1.0, 0.5, 0.1)}});
  // MakeRoger: max_relative_to_norm = 0.25 * [1..6]e-3, worst 1.5e-3 at (1, 2);
  // rms_relative_to_norm = 0.125 * [1..6]e-3, worst 7.5e-4; max_relative_to_element 6e-3.
  EXPECT_TRUE(std::regex_search(
      dut, std::regex(R"(roger +roger +\[0, 2\] +1\.500e-03 \(1,2\) +7\.500e-04 \(1,2\) +6\.000e-03 \(1,2\))")))
      << dut;
  EXPECT_TRUE(std::regex_search(dut, std::regex(R"(pade +pade +\[0, 1\] +2\.000e-01 \(1,2\))")))
      << dut;
}

TEST(FormatCrossingsJson, HasExactlyTheDocumentedKeysPerCrossing) {
  const std::vector<Crossing> crossings = sample::MakeCrossings();
  const std::string dut = FormatCrossingsJson(crossings, UnitSystem{});
  EXPECT_EQ(dut.rfind("{\"crossings\": [", 0), 0u) << dut;
  const std::vector<std::string> objects = CrossingLines(dut);
  ASSERT_EQ(objects.size(), crossings.size()) << dut;
  const std::vector<std::string> expected_keys = {
      "kind",           "method",          "fit",    "fit_name",
      "speed",          "speed_unit",      "frequency_hz",
      "frequency_rad_s", "reduced_frequency", "mode", "direction",
      "eigenvalue_real", "eigenvalue_imag"};
  for (const std::string& object : objects) EXPECT_EQ(Keys(object), expected_keys) << object;

  EXPECT_EQ(RawValue(objects[0], "kind"), "\"flutter\"");
  EXPECT_EQ(RawValue(objects[0], "method"), "\"root-locus\"");
  EXPECT_EQ(RawValue(objects[0], "fit"), "\"roger\"");
  EXPECT_EQ(RawValue(objects[0], "fit_name"), "\"roger\"");
  EXPECT_EQ(RawValue(objects[0], "speed_unit"), "\"m/s\"");
  EXPECT_EQ(RawValue(objects[1], "kind"), "\"divergence\"");
  EXPECT_EQ(RawValue(objects[2], "method"), "\"p-k\"");
  EXPECT_EQ(RawValue(objects[2], "fit"), "null");
  EXPECT_EQ(RawValue(objects[2], "fit_name"), "null");
  EXPECT_EQ(RawValue(objects[3], "direction"), "\"stabilizing\"");
  EXPECT_EQ(RawValue(objects[3], "mode"), "\"h/b\"");
}

TEST(FormatCrossingsJson, NumbersRoundTripExactly) {
  const std::vector<Crossing> crossings = sample::MakeCrossings();
  const std::vector<std::string> objects =
      CrossingLines(FormatCrossingsJson(crossings, UnitSystem{}));
  ASSERT_EQ(objects.size(), crossings.size());
  for (std::size_t i = 0; i < crossings.size(); ++i) {
    EXPECT_EQ(std::strtod(RawValue(objects[i], "speed").c_str(), nullptr), crossings[i].speed);
    EXPECT_EQ(std::strtod(RawValue(objects[i], "frequency_rad_s").c_str(), nullptr),
              crossings[i].frequency_rad_s);
    EXPECT_EQ(std::strtod(RawValue(objects[i], "reduced_frequency").c_str(), nullptr),
              crossings[i].reduced_frequency);
  }
}

TEST(FormatCrossingsJson, EscapesStringsAndWritesNonFiniteAsNull) {
  std::vector<Crossing> crossings = {sample::MakeCrossings()[0]};
  crossings[0].mode = "tab \"1\"\\\n";
  crossings[0].speed = std::numeric_limits<double>::infinity();
  const std::string dut = FormatCrossingsJson(crossings, UnitSystem{});
  EXPECT_NE(dut.find(R"("mode": "tab \"1\"\\\n")"), std::string::npos) << dut;
  EXPECT_NE(dut.find(R"("speed": null)"), std::string::npos) << dut;
}

TEST(FormatCrossingsJson, EmptyTableIsAnEmptyArray) {
  const std::string dut = FormatCrossingsJson({}, UnitSystem{});
  EXPECT_EQ(dut.rfind("{\"crossings\": [],", 0), 0u) << dut;
}

}  // namespace
}  // namespace adam
