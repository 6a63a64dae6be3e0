#include <gtest/gtest.h>

#include "engine/params.h"
#include "engine/settings.h"

namespace graspflow {
namespace {

TEST(ParseParam, IntegersRejectFractionsAndText) {
  ParamSpec spec{"n", ParamType::Int, int64_t{0}, 0, 10, {}, "", ""};
  EXPECT_EQ(std::get<int64_t>(*parse_param(spec, "7")), 7);
  const auto fraction = parse_param(spec, "7.5");
  ASSERT_FALSE(fraction);
  EXPECT_EQ(fraction.message(), "parameter 'n' expects an int, got '7.5'");
  const auto above = parse_param(spec, "11");
  ASSERT_FALSE(above);
  EXPECT_EQ(above.message(), "parameter 'n' = 11 is out of range [0, 10]");
}

TEST(ParseParam, DoublesAcceptExponentsAndRejectNonFinite) {
  ParamSpec spec{"x", ParamType::Double, 0.0, {}, {}, {}, "", ""};
  EXPECT_DOUBLE_EQ(std::get<double>(*parse_param(spec, "1e-3")), 1e-3);
  EXPECT_FALSE(parse_param(spec, "nan"));
  EXPECT_FALSE(parse_param(spec, "inf"));
  EXPECT_FALSE(parse_param(spec, ""));
}

TEST(ParseParam, BoolsAreTrueOrFalseOnly) {
  ParamSpec spec{"b", ParamType::Bool, false, {}, {}, {}, "", ""};
  EXPECT_TRUE(std::get<bool>(*parse_param(spec, "true")));
  EXPECT_FALSE(parse_param(spec, "yes"));
}

TEST(ParseParam, StringsWithChoices) {
  ParamSpec spec{"m", ParamType::String, std::string("a"), {}, {}, {"a", "b"}, "", ""};
  EXPECT_EQ(std::get<std::string>(*parse_param(spec, "b")), "b");
  const auto other = parse_param(spec, "c");
  ASSERT_FALSE(other);
  EXPECT_EQ(other.message(), "parameter 'm' must be one of a|b, got 'c'");
}

// --- settings: one declaration gives the specs and fills the struct ----------------------------

enum class Shape { Round, Square };

struct Inner {
  std::string folder = "out";
  static void declare(SettingList<Inner>& s) { s.add(&Inner::folder, "folder", "", "where"); }
};

struct Example {
  int count = 3;
  double radius_m = 0.25;
  bool verbose = false;
  Shape shape = Shape::Square;
  double low = 1, high = 2;
  Inner inner;
  static void declare(SettingList<Example>& s) {
    s.add(&Example::count, "count", "", "how many").range(0, 10);
    s.add(&Example::radius_m, "radius_m", "m", "how far");
    s.add(&Example::verbose, "verbose", "", "say more");
    s.add_choice(&Example::shape, "shape", "its outline", {{"round", Shape::Round}, {"square", Shape::Square}});
    s.add(&Example::low, "low", "", "the least");
    s.add(&Example::high, "high", "", "the most");
    s.include(&Example::inner);
    s.rule([](const Example& e) { return e.low < e.high ? Status::ok() : Status::error("low must be below high"); });
  }
};

TEST(Settings, TheDeclarationGivesTypesAndDefaultsFromTheMembers) {
  const auto& specs = settings_of<Example>().specs();
  ASSERT_EQ(specs.size(), 7u);
  EXPECT_EQ(specs[0].name, "count");
  EXPECT_EQ(specs[0].type, ParamType::Int);
  EXPECT_EQ(std::get<int64_t>(specs[0].default_value), 3);
  EXPECT_EQ(specs[0].range_str(), "[0, 10]");
  EXPECT_EQ(specs[1].type, ParamType::Double);
  EXPECT_EQ(specs[1].unit, "m");
  EXPECT_EQ(specs[2].type, ParamType::Bool);
  EXPECT_EQ(specs[3].type, ParamType::String);
  EXPECT_EQ(std::get<std::string>(specs[3].default_value), "square");
  EXPECT_EQ(specs[3].range_str(), "one of round|square");
  EXPECT_EQ(specs[6].name, "folder") << "an included struct's settings follow";
  EXPECT_EQ(std::get<std::string>(specs[6].default_value), "out");
}

TEST(Settings, ReadFillsEveryMemberFromParsedValues) {
  Params p = Params::defaults(settings_of<Example>().specs());
  p.set("count", *parse_param(settings_of<Example>().specs()[0], "7"));
  p.set("shape", std::string("round"));
  p.set("folder", std::string("pictures"));
  p.set("verbose", true);
  const Example e = read_settings<Example>(p);
  EXPECT_EQ(e.count, 7);
  EXPECT_DOUBLE_EQ(e.radius_m, 0.25);
  EXPECT_TRUE(e.verbose);
  EXPECT_EQ(e.shape, Shape::Round);
  EXPECT_EQ(e.inner.folder, "pictures");
}

TEST(Settings, RulesAcrossFieldsAreChecked) {
  Example e;
  EXPECT_TRUE(settings_of<Example>().check(e).is_ok());
  e.low = 5;
  const Status s = settings_of<Example>().check(e);
  ASSERT_FALSE(s.is_ok());
  EXPECT_EQ(s.message(), "low must be below high");
}

TEST(Settings, AMissingValueIsAProgrammingError) {
  Params p;  // not made from the specs
  EXPECT_THROW((void)read_settings<Example>(p), std::logic_error);
}

}  // namespace
}  // namespace graspflow
