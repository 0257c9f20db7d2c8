// Scene loader regressions found by the fuzzer (tests/fuzz/fuzz_scene.cpp) and the cli battery
// (tests/cli/bad_inputs.sh): every bad input is an InputError with a one-line message, and every
// loaded scene writes itself back as TOML that loads to the same values.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "engine/scene/scene.h"
#include "engine/util/errors.h"

using spreadlab::InputError;
using spreadlab::scene::Scene;

namespace {

std::string error_of(const std::string& text) {
  try {
    Scene::parse(text, "f.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A string value with control characters (TOML escapes) was written back unescaped: to_toml
// gave a newline inside a basic string, which is not TOML, and the reload failed.
TEST(SceneFile, StringWithControlCharactersRoundTrips) {
  const Scene sc = Scene::parse("[powder]\nshapes_file = \"a\\nb\\u0001c\\td\\u007f\\\"\\\\\"\n", "f.toml");
  EXPECT_EQ(sc.str("powder.shapes_file"), std::string("a\nb\x01" "c\td\x7f\"\\"));
  const std::string back = sc.to_toml();
  const Scene again = Scene::parse(back, "back.toml");
  EXPECT_EQ(again.str("powder.shapes_file"), sc.str("powder.shapes_file"));
  EXPECT_EQ(again.to_toml(), back);
}

TEST(SceneFile, SetValueWithControlCharactersIsNotAFailure) {
  Scene sc;
  sc.set_value("powder.shapes_file", std::string("x\ny"), "test");
  EXPECT_EQ(sc.str("powder.shapes_file"), "x\ny");
}

// Messages quote the user's text; a quoted key or a value with a newline kept the message from
// being one line.
TEST(SceneFile, MessagesStayOneLine) {
  const std::string unknown_key = error_of("\"bad\\nkey\" = 1\n");
  ASSERT_FALSE(unknown_key.empty());
  EXPECT_EQ(unknown_key.find('\n'), std::string::npos) << unknown_key;
  EXPECT_NE(unknown_key.find("f.toml:1: unknown key 'bad\\x0Akey'"), std::string::npos) << unknown_key;

  const std::string section = error_of("[\"a\\u001bb\"]\nq = 1\n");
  EXPECT_EQ(section.find('\x1b'), std::string::npos) << section;
  EXPECT_NE(section.find("unknown section"), std::string::npos) << section;

  const std::string choice = error_of("[contact]\nnormal = \"jkr\\n\"\n");
  EXPECT_EQ(choice.find('\n'), std::string::npos) << choice;
  EXPECT_NE(choice.find("key 'contact.normal': 'jkr\\x0A' is not one of: hertz, jkr"), std::string::npos) << choice;

  try {
    Scene sc;
    sc.set("blade.sp\ned=1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

TEST(SceneFile, LongQuotedTextIsCut) {
  const std::string key(5000, 'k');
  const std::string msg = error_of(key + " = 1\n");
  EXPECT_LT(msg.size(), 300u) << msg.size();
  EXPECT_NE(msg.find("unknown key 'kkkk"), std::string::npos);
}

// did_you_mean was O(len^2) per schema key: a long misspelt key cost seconds.
TEST(SceneFile, DidYouMeanOnAHugeKeyIsQuick) {
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(spreadlab::scene::did_you_mean(std::string(100000, 'x')), "");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_EQ(spreadlab::scene::did_you_mean("blade.gap_ovr_D"), "blade.gap_over_D");
}

TEST(SceneFile, NonFiniteAndRangeErrorsNameFileLineAndKey) {
  EXPECT_EQ(error_of("[blade]\nspeed = nan\n"), "f.toml:2: key 'blade.speed': must be finite, got nan");
  EXPECT_EQ(error_of("[blade]\nspeed = -inf\n"), "f.toml:2: key 'blade.speed': must be finite, got -inf");
  EXPECT_NE(error_of("[blade]\ngap_over_D = -1.0\n").find("f.toml:2: key 'blade.gap_over_D': value -1.0 out of range"),
            std::string::npos);
  EXPECT_NE(error_of("[blade\n").find("f.toml:1: TOML syntax error"), std::string::npos);
  EXPECT_NE(error_of("[[blade]]\nspeed = 1.0\n").find("f.toml:1"), std::string::npos);
}
