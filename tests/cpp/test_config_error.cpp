#include <gtest/gtest.h>

#include <limits>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

TEST(ConfigError, NamesFieldAndValue) {
  try {
    RequirePositive("plant.m_d", -3.0);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "plant.m_d");
    EXPECT_NE(std::string(e.what()).find("plant.m_d"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("-3"), std::string::npos);
  }
}

TEST(ConfigError, RejectsNanAndInfinity) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(RequireFinite("x", nan), ConfigError);
  EXPECT_THROW(RequireNonNegative("x", std::numeric_limits<double>::infinity()), ConfigError);
  EXPECT_THROW(RequireInRange("x", nan, 0.0, 1.0), ConfigError);
  EXPECT_NO_THROW(RequireInRange("x", 1.0, 0.0, 1.0));
  EXPECT_NO_THROW(RequireNonNegative("x", 0.0));
  EXPECT_THROW(RequirePositive("x", 0.0), ConfigError);
}

}  // namespace
}  // namespace activeseat
