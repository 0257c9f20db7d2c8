// Scene files: defaults, validation errors naming file/line/key, --set overrides, the written
// scene.toml round trip, and the derived surface energy of paper Eq. 4.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "engine/core/results_version.h"
#include "engine/scene/scene.h"
#include "engine/scene/spreading_case.h"
#include "engine/util/errors.h"

using spreadlab::InputError;
using spreadlab::scene::Scene;
using spreadlab::scene::find_key;
using spreadlab::scene::schema;

namespace {
std::string error_of(const std::string& text) {
  try {
    Scene::parse(text, "s.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SceneSchema, EveryKeyHasADocumentedDefaultWithinItsRange) {
  for (const auto& k : spreadlab::scene::schema()) {
    EXPECT_FALSE(k.doc.empty()) << k.key;
    EXPECT_NE(k.key.find('.'), std::string::npos) << k.key;
  }
  const Scene s;  // constructing and reading every default must work
  EXPECT_DOUBLE_EQ(s.num("blade.gap_over_D"), 1.5);
  EXPECT_DOUBLE_EQ(s.num("blade.speed"), 0.08);
  EXPECT_EQ(s.integer("run.seed"), 1);
}

TEST(SceneSchema, UnknownKeyNamesFileLineAndSuggestsTheClosestKey) {
  const std::string e = error_of("[blade]\nspeed = 0.1\ngapp_over_D = 2.0\n");
  EXPECT_NE(e.find("s.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("blade.gapp_over_D"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'blade.gap_over_D'"), std::string::npos) << e;
}

TEST(SceneSchema, UnknownSectionIsAnError) {
  const std::string e = error_of("[blad]\nspeed = 0.1\n");
  EXPECT_NE(e.find("unknown section [blad]"), std::string::npos) << e;
}

TEST(SceneSchema, WrongTypeOutOfRangeAndNonFiniteNameTheKey) {
  EXPECT_NE(error_of("[blade]\nspeed = \"fast\"\n").find("key 'blade.speed': must be a number"), std::string::npos);
  const std::string range = error_of("[blade]\nspeed = -1.0\n");
  EXPECT_NE(range.find("key 'blade.speed': value -1"), std::string::npos) << range;
  EXPECT_NE(range.find("out of range"), std::string::npos) << range;
  EXPECT_NE(error_of("[blade]\nspeed = nan\n").find("key 'blade.speed': must be finite"), std::string::npos);
  EXPECT_NE(error_of("[blade]\nspeed = inf\n").find("must be finite"), std::string::npos);
  EXPECT_NE(error_of("[powder]\nclumps = 2.5\n").find("key 'powder.clumps': must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[powder]\nshape = \"cubes\"\n").find("'cubes' is not one of: clumps, spheres"),
            std::string::npos);
  EXPECT_NE(error_of("[blade\n").find("TOML syntax error"), std::string::npos);
}

TEST(SceneSchema, SetOverridesAnyKeyWithTheSameChecks) {
  Scene s;
  s.set("blade.gap_over_D=2.5");
  s.set("powder.shape=spheres");  // a bare word is a string
  s.set("run.seed=7");
  EXPECT_DOUBLE_EQ(s.num("blade.gap_over_D"), 2.5);
  EXPECT_EQ(s.str("powder.shape"), "spheres");
  EXPECT_EQ(s.integer("run.seed"), 7);
  EXPECT_THROW(s.set("blade.gap_over_D=-3"), InputError);
  EXPECT_THROW(s.set("blade.gapover_D=2"), InputError);
  EXPECT_THROW(s.set("no_equals_sign"), InputError);
}

TEST(SceneSchema, WrittenSceneParsesBackToTheSameValues) {
  Scene s;
  s.set("blade.gap_over_D=2.25");
  s.set("powder.psd_um=[10, 20, 30]");
  s.set("powder.psd_cdf=[0, 0.5, 1]");
  const std::string text = s.to_toml({{"material", {"gamma used = ..."}}});
  const Scene back = Scene::parse(text, "written.toml");
  EXPECT_EQ(back.hash_of({""}), s.hash_of({""}));
  EXPECT_NE(text.find("# derived: gamma used"), std::string::npos);
  EXPECT_NE(text.find("gap_over_D = 2.25  #"), std::string::npos);
}

// The caches of computed results key a scene with the engine's results version
// (engine/core/results_version.h): a salt changes the hash, none leaves it as it was.
TEST(SceneSchema, HashSaltKeysTheResultsVersion) {
  Scene s;
  s.set("blade.gap_over_D=2.25");
  EXPECT_EQ(s.hash_of({""}, ""), s.hash_of({""}));
  EXPECT_NE(s.hash_of({""}, "results=2;"), s.hash_of({""}));
  EXPECT_NE(s.hash_of({""}, "results=2;"), s.hash_of({""}, "results=3;"));
  EXPECT_EQ(spreadlab::results_salt(), "results=" + std::to_string(spreadlab::kResultsVersion) + ";");
}

// A neutral key (KeySpec::neutral: speed only, the same results bit for bit, e.g. the Verlet
// skin; tests/core/test_neighbours.cpp) is left out of every hash, so runs that differ in it
// share their cache entries, and adding one to the schema keeps every existing cache key.
TEST(SceneSchema, NeutralKeysAreLeftOutOfTheHashes) {
  Scene s;
  const std::string h = s.hash_of({""}), h_run = s.hash_of({"run."});
  ASSERT_NE(find_key("run.skin_over_rmin"), nullptr);
  EXPECT_TRUE(find_key("run.skin_over_rmin")->neutral);
  s.set("run.skin_over_rmin=1.2");
  EXPECT_DOUBLE_EQ(s.num("run.skin_over_rmin"), 1.2);
  EXPECT_EQ(s.hash_of({""}), h);
  EXPECT_EQ(s.hash_of({"run."}), h_run);
  s.set("run.seed=8");  // a key that changes results does change them
  EXPECT_NE(s.hash_of({""}), h);
  // run.balance_threads: the threads' cuts (tests/core/test_loop_split.cpp)
  ASSERT_NE(find_key("run.balance_threads"), nullptr);
  EXPECT_TRUE(find_key("run.balance_threads")->neutral);
  Scene b;
  b.set("run.balance_threads=false");
  EXPECT_FALSE(b.flag("run.balance_threads"));
  EXPECT_EQ(b.hash_of({""}), Scene{}.hash_of({""}));
  // run.close_list: the rows' close list (tests/core/test_close_list.cpp)
  ASSERT_NE(find_key("run.close_list"), nullptr);
  EXPECT_TRUE(find_key("run.close_list")->neutral);
  Scene c;
  c.set("run.close_list=false");
  EXPECT_FALSE(c.flag("run.close_list"));
  EXPECT_EQ(c.hash_of({""}), Scene{}.hash_of({""}));
  // run.contact_lanes: the contacts' vector lanes (tests/core/test_pair_lanes.cpp)
  ASSERT_NE(find_key("run.contact_lanes"), nullptr);
  EXPECT_TRUE(find_key("run.contact_lanes")->neutral);
  Scene l;
  l.set("run.contact_lanes=off");
  EXPECT_EQ(l.str("run.contact_lanes"), "off");
  EXPECT_EQ(l.hash_of({""}), Scene{}.hash_of({""}));
  EXPECT_THROW(l.set("run.contact_lanes=16"), InputError);  // not one of widest, avx2, off
  // run.skin_tune: the skin tuned as the run goes (tests/core/test_skin_tuner.cpp)
  ASSERT_NE(find_key("run.skin_tune"), nullptr);
  EXPECT_TRUE(find_key("run.skin_tune")->neutral);
  Scene st;
  st.set("run.skin_tune=true");
  EXPECT_TRUE(st.flag("run.skin_tune"));
  EXPECT_EQ(st.hash_of({""}), Scene{}.hash_of({""}));
  size_t neutral = 0;
  for (const auto& k : schema()) neutral += k.neutral;
  EXPECT_EQ(neutral, 5u);  // only what a test shows to be neutral (add it here with its test)
}

// run.contact_lanes reaches the model as the widest lanes the contacts may take.
TEST(SceneSchema, ContactLanesSetTheModelsLaneWidth) {
  for (const auto& [value, width] : {std::pair{"widest", 8}, std::pair{"avx2", 4}, std::pair{"off", 0}}) {
    Scene s;
    s.set("powder.clumps=20");
    s.set(std::string("run.contact_lanes=") + value);
    const spreadlab::Model m = spreadlab::scene::build_model(s, spreadlab::scene::sample_case_powder(s));
    EXPECT_EQ(m.stepping.contact_lane_width, width) << value;
  }
}

TEST(SceneSchema, SurfaceEnergyFollowsPaperEq4) {
  // 9 mJ/m^2 at 211 GPa -> (2.1/211)^(2/5) x 9 = 1.43 mJ/m^2 at 2.1 GPa (paper: 1.4)
  Scene s;
  const double g = spreadlab::scene::scaled_gamma(s, 2.1e9);
  EXPECT_NEAR(g, 9e-3 * std::pow(2.1 / 211.0, 0.4), 1e-12);
  EXPECT_NEAR(g, 1.4e-3, 0.05e-3);
  s.set("material.scale_gamma=false");
  EXPECT_DOUBLE_EQ(spreadlab::scene::scaled_gamma(s, 2.1e9), 9e-3);
  s.set("material.cohesion_multiplier=2");
  EXPECT_DOUBLE_EQ(spreadlab::scene::scaled_gamma(s, 2.1e9), 18e-3);
}

TEST(SceneSchema, PresetsLoadAndTheirGeometryFits) {
  for (const char* name : {"ci", "demo", "paper", "paper-lite"}) {
    const std::string path = std::string(SPREADLAB_SOURCE_DIR) + "/assets/scenes/" + name + ".toml";
    Scene s;
    ASSERT_NO_THROW(s = Scene::load(path)) << path;
    // domain long enough: blade start + layer + blade thickness + heap
    const double need = s.num("blade.start_over_D") + s.num("run.layer_length_over_D") +
                        s.num("blade.thickness_over_D") + s.num("bed.heap_length_over_D");
    EXPECT_LE(need, s.num("domain.length_over_D")) << name;
  }
}
