#include "caoa/util/enum_names.h"

#include <gtest/gtest.h>

#include <string>

#include "caoa/util/check.h"

namespace caoa {
namespace {

enum class Fruit { kApple, kPear, kPlum, kFig };

constexpr EnumName<Fruit> kFruitNames[] = {
    {Fruit::kApple, "apple"},
    {Fruit::kPear, "pear"},
    {Fruit::kPlum, "Plum"},
};

TEST(EnumNames, NamesAndFallbacks) {
  EXPECT_STREQ(EnumNameOr(kFruitNames, Fruit::kPear, "?"), "pear");
  EXPECT_STREQ(EnumNameOr(kFruitNames, Fruit::kFig, "?"), "?");
  EXPECT_STREQ(EnumNameOrDie(kFruitNames, Fruit::kPlum, "Fruit"), "Plum");
  try {
    EnumNameOrDie(kFruitNames, Fruit::kFig, "Fruit");
    FAIL() << "did not throw";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("unknown Fruit 3"), std::string::npos) << error.what();
  }
}

TEST(EnumNames, FindIsExactUnlessAskedOtherwise) {
  EXPECT_EQ(FindEnum(kFruitNames, "apple"), Fruit::kApple);
  EXPECT_EQ(FindEnum(kFruitNames, "Plum"), Fruit::kPlum);
  EXPECT_EQ(FindEnum(kFruitNames, "plum"), std::nullopt);
  EXPECT_EQ(FindEnum(kFruitNames, "plum", /*ignore_case=*/true), Fruit::kPlum);
  EXPECT_EQ(FindEnum(kFruitNames, "PEAR", /*ignore_case=*/true), Fruit::kPear);
  // Prefixes and extensions of a name are other names.
  EXPECT_EQ(FindEnum(kFruitNames, "pea", /*ignore_case=*/true), std::nullopt);
  EXPECT_EQ(FindEnum(kFruitNames, "pears", /*ignore_case=*/true), std::nullopt);
  EXPECT_EQ(FindEnum(kFruitNames, ""), std::nullopt);
}

TEST(EnumNames, ListsReadAsEnglish) {
  EXPECT_EQ(EnumNameList(kFruitNames), "apple, pear or Plum");
  constexpr EnumName<Fruit> kTwo[] = {{Fruit::kApple, "apple"}, {Fruit::kFig, "fig"}};
  EXPECT_EQ(EnumNameList(kTwo), "apple or fig");
  constexpr EnumName<Fruit> kOne[] = {{Fruit::kFig, "fig"}};
  EXPECT_EQ(EnumNameList(kOne), "fig");
}

TEST(EnumNames, ParseThrowsInputErrorListingTheNames) {
  EXPECT_EQ(ParseEnum(kFruitNames, "pear", "--fruit", "fruit"), Fruit::kPear);
  try {
    ParseEnum(kFruitNames, "kiwi", "--fruit", "fruit");
    FAIL() << "did not throw";
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), "--fruit");
    EXPECT_EQ(error.reason(), "unknown fruit 'kiwi' (apple, pear or Plum)");
  }
  try {
    ParseEnum(kFruitNames, "kiwi", "", "fruit", "expected ");
    FAIL() << "did not throw";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), "unknown fruit 'kiwi' (expected apple, pear or Plum)");
  }
}

}  // namespace
}  // namespace caoa
