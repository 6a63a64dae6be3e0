#include <gtest/gtest.h>

#include "engine/params.h"

namespace graspflow {
namespace {

TEST(ParseParam, IntegersRejectFractionsAndText) {
  ParamSpec spec{"n", ParamType::Int, int64_t{0}, 0, 10, {}, "", ""};
  std::string error;
  EXPECT_EQ(std::get<int64_t>(*parse_param(spec, "7", error)), 7);
  EXPECT_FALSE(parse_param(spec, "7.5", error));
  EXPECT_EQ(error, "parameter 'n' expects an int, got '7.5'");
  EXPECT_FALSE(parse_param(spec, "11", error));
  EXPECT_EQ(error, "parameter 'n' = 11 is out of range [0, 10]");
}

TEST(ParseParam, DoublesAcceptExponentsAndRejectNonFinite) {
  ParamSpec spec{"x", ParamType::Double, 0.0, {}, {}, {}, "", ""};
  std::string error;
  EXPECT_DOUBLE_EQ(std::get<double>(*parse_param(spec, "1e-3", error)), 1e-3);
  EXPECT_FALSE(parse_param(spec, "nan", error));
  EXPECT_FALSE(parse_param(spec, "inf", error));
  EXPECT_FALSE(parse_param(spec, "", error));
}

TEST(ParseParam, BoolsAreTrueOrFalseOnly) {
  ParamSpec spec{"b", ParamType::Bool, false, {}, {}, {}, "", ""};
  std::string error;
  EXPECT_TRUE(std::get<bool>(*parse_param(spec, "true", error)));
  EXPECT_FALSE(parse_param(spec, "yes", error));
}

TEST(ParseParam, StringsWithChoices) {
  ParamSpec spec{"m", ParamType::String, std::string("a"), {}, {}, {"a", "b"}, "", ""};
  std::string error;
  EXPECT_EQ(std::get<std::string>(*parse_param(spec, "b", error)), "b");
  EXPECT_FALSE(parse_param(spec, "c", error));
  EXPECT_EQ(error, "parameter 'm' must be one of a|b, got 'c'");
}

}  // namespace
}  // namespace graspflow
