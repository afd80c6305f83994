#include "common/result.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace toonface {
namespace {

Result<int> half(int v) {
  if (v % 2 != 0) return Error{"odd: " + std::to_string(v)};
  return v / 2;
}

TEST(Result, HoldsValueOrError) {
  auto ok = half(4);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(*ok, 2);
  auto bad = half(3);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "odd: 3");
}

TEST(Result, MovesOnlyTypes) {
  Result<std::unique_ptr<int>> r = std::make_unique<int>(7);
  std::unique_ptr<int> p = std::move(r).value();
  EXPECT_EQ(*p, 7);
}

TEST(ResultDeathTest, ValueOfAnErrorAbortsWithTheMessage) {
  EXPECT_DEATH((void)half(3).value(), "odd: 3");
}

TEST(Status, DefaultIsSuccess) {
  Status s;
  EXPECT_TRUE(s.ok());
  Status failed = Error{"x"};
  EXPECT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().message, "x");
}

}  // namespace
}  // namespace toonface
