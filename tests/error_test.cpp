#include "il/core/error.h"

#include <gtest/gtest.h>

#include "il/scenes/scene.h"

namespace il {
namespace {

TEST(ErrorMessage, ControlCharactersAreEscapedToOneLine) {
  const IoError e(std::string("a.json: /name is 'x\ny\tz\x01\x1b[2J'"));
  EXPECT_EQ(std::string(e.what()), "a.json: /name is 'x\\ny\\tz\\x01\\x1b[2J'");
}

TEST(ErrorMessage, LongValuesAreCutKeepingTheStartAndValidUtf8) {
  // "é" is two bytes: a cut must not split it.
  std::string value;
  for (int i = 0; i < 500'000; ++i) value += "é";
  const ConfigError e("scene.json: /drivers/0/type is '" + value + "' (valid: rigid)");
  const std::string m = e.what();
  EXPECT_LE(m.size(), kMaxErrorMessageBytes + 40);
  EXPECT_EQ(m.rfind("scene.json: /drivers/0/type is '", 0), 0u);
  EXPECT_NE(m.find("bytes cut ...]"), std::string::npos);
  EXPECT_NE(m.find("(valid: rigid)"), std::string::npos);
  for (std::size_t i = 0; i + 1 < m.size(); ++i) {  // no lone half of an "é"
    if (static_cast<unsigned char>(m[i]) == 0xC3) {
      EXPECT_EQ(static_cast<unsigned char>(m[i + 1]), 0xA9) << i;
    }
  }
  EXPECT_EQ(std::string(ConfigError("short").what()), "short");
}

// Regression (hostile input): a 1 MB string in a scene came back whole in the error.
TEST(ErrorMessage, AHugeValueInASceneGivesAShortMessage) {
  const std::string huge(1'000'000, 'x');
  try {
    scenes::parseScene(
        R"({"object": {"mesh": "builtin:box"}, "drivers": [{"type": ")" + huge + R"("}]})",
        "huge.json");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_LE(m.size(), kMaxErrorMessageBytes + 40);
    EXPECT_EQ(m.rfind("huge.json: /drivers/0/type is 'xxx", 0), 0u) << m.substr(0, 80);
  }
}

}  // namespace
}  // namespace il
