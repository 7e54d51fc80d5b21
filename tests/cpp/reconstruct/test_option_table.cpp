// The option table (reconstruct/option_table.h) and the presets (reconstruct_options.h): every
// key reads and writes its own struct field, values round-trip as values and as text, bad
// values name their key, and the dissertation preset changes exactly what its code sets.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "../test_helpers.h"
#include "infermod/base/error.h"
#include "infermod/reconstruct/option_table.h"

namespace infermod {
namespace {

using test::error_message;
using test::mentions;

// The choices' names as docs/options.md spells them, written out here so that a renamed or
// remapped choice shows up.
std::string ground_name(GroundRemoval g) {
  switch (g) {
    case GroundRemoval::Auto:
      return "auto";
    case GroundRemoval::On:
      return "on";
    case GroundRemoval::Off:
      return "off";
  }
  return "?";
}

std::string removal_name(RemovalMode m) { return m == RemovalMode::Surface ? "surface" : "box"; }

std::string solid_mesh_name(SolidMesh m) { return m == SolidMesh::Faces ? "faces" : "samples"; }

std::string challenge_name(SweepChallenge c) {
  switch (c) {
    case SweepChallenge::Never:
      return "never";
    case SweepChallenge::Noisy:
      return "noisy";
    case SweepChallenge::Always:
      return "always";
  }
  return "?";
}

OptionValue integer(std::int64_t x) { return x; }
OptionValue text(const char* s) { return std::string(s); }
OptionValue list(std::vector<double> v) { return v; }

/// The message of set_option(options, key, value), "" when it is accepted.
std::string set_error(const std::string& key, const OptionValue& value) {
  ReconstructOptions o;
  return error_message([&] { set_option(o, key, value); });
}

std::string set_text_error(const std::string& key, const std::string& value) {
  ReconstructOptions o;
  return error_message([&] { set_option_text(o, key, value); });
}

TEST(OptionTable, EveryKeyIsUniqueDocumentedAndListedStageByStage) {
  const std::vector<OptionInfo> table = option_table();
  ASSERT_FALSE(table.empty());
  std::set<std::string> keys;
  // The documented order: templates, prepare, ..., solid, then seed, each stage in one run.
  const std::vector<std::string> stages{"templates", "prepare", "calibrate", "search", "structure", "verify",
                                        "compete",   "sweep",   "remove",    "solid",  "seed"};
  std::size_t stage = 0;
  for (const OptionInfo& info : table) {
    EXPECT_TRUE(keys.insert(info.key).second) << "repeated key " << info.key;
    EXPECT_FALSE(info.doc.empty()) << info.key;
    EXPECT_EQ(info.doc.find('\n'), std::string::npos) << info.key << ": the doc is one line";
    EXPECT_FALSE(info.range.empty()) << info.key;
    const std::string prefix = info.key.substr(0, info.key.find('.'));
    while (stage < stages.size() && stages[stage] != prefix) ++stage;
    EXPECT_LT(stage, stages.size()) << info.key << " is out of stage order or of no known stage";
    if (info.type == OptionType::Choice) {
      ASSERT_FALSE(info.choices.empty()) << info.key;
      std::string joined;
      for (const auto& c : info.choices) joined += (joined.empty() ? "" : "|") + c;
      EXPECT_EQ(info.range, joined) << info.key;
    } else {
      EXPECT_TRUE(info.choices.empty()) << info.key;
    }
    EXPECT_EQ(option_info(info.key).key, info.key);
  }
  for (const UserOption& u : user_options()) EXPECT_EQ(keys.count(u.key), 1u) << u.name << " -> " << u.key;
}

TEST(OptionTable, DefaultPresetReadsBackTheStructsDefaults) {
  const ReconstructOptions d{};
  const ReconstructOptions p = reconstruct_preset("default");
  EXPECT_EQ(p.preset, "default");
  // Flags.
  EXPECT_EQ(get_option(p, "search.sign_flips"), OptionValue(d.search.sign_flips));
  EXPECT_EQ(get_option(p, "sweep.enabled"), OptionValue(d.sweep.enabled));
  EXPECT_EQ(get_option(p, "solid.mls"), OptionValue(d.solid.object.surface.project));
  // Integers.
  EXPECT_EQ(get_option(p, "search.ring"), integer(d.search.ring));
  EXPECT_EQ(get_option(p, "templates.omega"), integer(d.templates.analysis.omega));
  EXPECT_EQ(get_option(p, "search.seeds_per_batch"), integer(d.search.seeds_per_batch));
  EXPECT_EQ(get_option(p, "seed"), integer(static_cast<std::int64_t>(d.seed)));
  // Reals.
  EXPECT_EQ(get_option(p, "verify.min_coverage"), OptionValue(d.verify.min_coverage));
  EXPECT_EQ(get_option(p, "templates.alpha"), OptionValue(d.templates.analysis.alpha_degrees));
  EXPECT_EQ(get_option(p, "prepare.noise"), OptionValue(d.prepare.noise));
  EXPECT_EQ(get_option(p, "sweep.distance_step_fraction"), OptionValue(d.sweep.voting.distance_step_fraction));
  // Choices.
  EXPECT_EQ(get_option(p, "prepare.ground"), OptionValue(ground_name(d.prepare.ground)));
  EXPECT_EQ(get_option(p, "remove.mode"), OptionValue(removal_name(d.remove.mode)));
  EXPECT_EQ(get_option(p, "sweep.challenge"), OptionValue(challenge_name(d.sweep.challenge)));
  EXPECT_EQ(get_option(p, "solid.mesh"), OptionValue(solid_mesh_name(d.solid.object.mesh)));
  // Lists.
  EXPECT_EQ(get_option(p, "search.scales"), list(d.search.scales));
  EXPECT_EQ(get_option(p, "verify.polish_steps"), list(d.verify.polish_steps));
  // A point: none is the empty list.
  ASSERT_FALSE(d.prepare.viewpoint.has_value());
  EXPECT_EQ(get_option(p, "prepare.viewpoint"), list({}));
}

TEST(OptionTable, EachKeyReadsItsOwnField) {
  // Values no default has, so that a key reading a neighbor's field cannot pass.
  ReconstructOptions o;
  o.search.ring = 1;
  o.templates.analysis.max_ring = 7;
  o.search.min_points = 11;
  o.verify.min_coverage = 0.375;
  o.verify.min_purity = 0.625;
  o.prepare.ground = GroundRemoval::On;
  o.remove.mode = RemovalMode::BoundingBox;
  o.search.scales = {0.75, 1.5};
  o.prepare.viewpoint = Eigen::Vector3f(1.0f, -2.0f, 0.5f);
  o.solid.object.surface.project = !o.solid.object.surface.project;
  o.solid.object.mesh = SolidMesh::Samples;
  EXPECT_EQ(get_option(o, "search.ring"), integer(1));
  EXPECT_EQ(get_option(o, "templates.max_ring"), integer(7));
  EXPECT_EQ(get_option(o, "search.min_points"), integer(11));
  EXPECT_EQ(get_option(o, "verify.min_coverage"), OptionValue(0.375));
  EXPECT_EQ(get_option(o, "verify.min_purity"), OptionValue(0.625));
  EXPECT_EQ(get_option(o, "prepare.ground"), text("on"));
  EXPECT_EQ(get_option(o, "remove.mode"), text("box"));
  EXPECT_EQ(get_option(o, "search.scales"), list({0.75, 1.5}));
  EXPECT_EQ(get_option(o, "prepare.viewpoint"), list({1.0, -2.0, 0.5}));
  EXPECT_EQ(get_option(o, "solid.mls"), OptionValue(o.solid.object.surface.project));
  EXPECT_EQ(get_option(o, "solid.mesh"), text("samples"));
}

TEST(OptionTable, SetOptionRoundTripsEveryType) {
  ReconstructOptions o;
  set_option(o, "search.sign_flips", false);
  EXPECT_FALSE(o.search.sign_flips);
  set_option(o, "templates.omega", integer(3));
  EXPECT_EQ(o.templates.analysis.omega, 3);
  set_option(o, "templates.omega", 4.0);  // a whole real is an integer
  EXPECT_EQ(o.templates.analysis.omega, 4);
  set_option(o, "verify.min_coverage", 0.42);
  EXPECT_EQ(o.verify.min_coverage, 0.42);
  set_option(o, "verify.min_coverage", integer(1));  // an integer is a real
  EXPECT_EQ(o.verify.min_coverage, 1.0);
  set_option(o, "remove.mode", text("box"));
  EXPECT_EQ(o.remove.mode, RemovalMode::BoundingBox);
  set_option(o, "sweep.challenge", text("always"));
  EXPECT_EQ(o.sweep.challenge, SweepChallenge::Always);
  for (const SolidMesh m : {SolidMesh::Samples, SolidMesh::Faces}) {
    set_option(o, "solid.mesh", OptionValue(solid_mesh_name(m)));
    EXPECT_EQ(o.solid.object.mesh, m) << solid_mesh_name(m);
  }
  set_option(o, "search.scales", list({0.8, 1.25}));
  EXPECT_EQ(o.search.scales, (std::vector<double>{0.8, 1.25}));
  set_option(o, "verify.polish_steps", list({}));
  EXPECT_TRUE(o.verify.polish_steps.empty());
  set_option(o, "prepare.viewpoint", list({1.0, -2.0, 0.5}));
  ASSERT_TRUE(o.prepare.viewpoint.has_value());
  EXPECT_EQ(*o.prepare.viewpoint, Eigen::Vector3f(1.0f, -2.0f, 0.5f));
  set_option(o, "prepare.viewpoint", list({}));
  EXPECT_FALSE(o.prepare.viewpoint.has_value());
  set_option(o, "seed", integer(12345));
  EXPECT_EQ(o.seed, 12345u);
}

TEST(OptionTable, SetOptionTextReadsEveryType) {
  ReconstructOptions o;
  for (const auto& [word, value] : std::vector<std::pair<std::string, bool>>{
           {"false", false}, {"true", true}, {"off", false}, {"on", true}, {"0", false}, {"1", true}}) {
    set_option_text(o, "search.sign_flips", word);
    EXPECT_EQ(o.search.sign_flips, value) << word;
  }
  set_option_text(o, "search.ring", "1");
  EXPECT_EQ(o.search.ring, 1);
  set_option_text(o, "verify.max_violation_ratio", "0.125");
  EXPECT_EQ(o.verify.max_violation_ratio, 0.125);
  for (const GroundRemoval g : {GroundRemoval::Auto, GroundRemoval::On, GroundRemoval::Off}) {
    set_option_text(o, "prepare.ground", ground_name(g));
    EXPECT_EQ(o.prepare.ground, g) << ground_name(g);
  }
  set_option_text(o, "search.scales", "0.5, 2");
  EXPECT_EQ(o.search.scales, (std::vector<double>{0.5, 2.0}));
  set_option_text(o, "verify.polish_steps", "");
  EXPECT_TRUE(o.verify.polish_steps.empty());
  set_option_text(o, "prepare.viewpoint", "0.25,-1,3");
  ASSERT_TRUE(o.prepare.viewpoint.has_value());
  EXPECT_EQ(*o.prepare.viewpoint, Eigen::Vector3f(0.25f, -1.0f, 3.0f));
  set_option_text(o, "prepare.viewpoint", "none");
  EXPECT_FALSE(o.prepare.viewpoint.has_value());
}

TEST(OptionTable, EveryValueRoundTripsThroughItsText) {
  // The dissertation preset has an empty list, no viewpoint and other choices than the default.
  for (const std::string& preset : preset_names()) {
    const ReconstructOptions from = reconstruct_preset(preset);
    ReconstructOptions to = reconstruct_preset(preset == "default" ? "dissertation" : "default");
    to.prepare.viewpoint = Eigen::Vector3f(1.5f, 2.0f, -0.25f);
    for (const OptionInfo& info : option_table())
      set_option_text(to, info.key, option_text(get_option(from, info.key)));
    EXPECT_TRUE(changed_options(from, to).empty()) << preset;
  }
}

TEST(OptionTable, OutOfRangeValuesNameTheirKey) {
  EXPECT_TRUE(mentions(set_error("search.ring", integer(3)), "search.ring"));
  EXPECT_TRUE(mentions(set_error("search.ring", integer(-1)), "search.ring"));
  EXPECT_TRUE(mentions(set_error("verify.min_coverage", 1.5), "verify.min_coverage"));
  EXPECT_TRUE(mentions(set_error("search.tolerance_step", 0.0), "search.tolerance_step"));  // (0, 1) is open
  EXPECT_TRUE(mentions(set_error("search.tolerance_step", 1.0), "search.tolerance_step"));
  EXPECT_TRUE(mentions(set_error("prepare.noise", std::nan("")), "prepare.noise"));
  EXPECT_TRUE(mentions(set_error("templates.omega", integer(0)), "templates.omega"));
  EXPECT_TRUE(mentions(set_error("search.scales", list({})), "search.scales"));  // at least one scale
  EXPECT_TRUE(mentions(set_error("search.scales", list({1.0, 0.0})), "search.scales"));
  EXPECT_TRUE(mentions(set_error("verify.polish_steps", list({0.5, -0.25})), "verify.polish_steps"));
  EXPECT_TRUE(mentions(set_error("prepare.viewpoint", list({1.0, 2.0})), "prepare.viewpoint"));
  EXPECT_TRUE(mentions(set_error("remove.mode", text("sphere")), "remove.mode"));
  // Just inside the ranges is accepted.
  EXPECT_EQ(set_error("search.ring", integer(0)), "");
  EXPECT_EQ(set_error("verify.min_coverage", 1.0), "");
  EXPECT_EQ(set_error("search.tolerance_step", 0.999), "");
}

TEST(OptionTable, WrongTypesNameTheirKey) {
  EXPECT_TRUE(mentions(set_error("search.ring", text("two")), "search.ring"));
  EXPECT_TRUE(mentions(set_error("search.ring", 1.5), "search.ring"));
  EXPECT_TRUE(mentions(set_error("search.sign_flips", integer(1)), "search.sign_flips"));
  EXPECT_TRUE(mentions(set_error("verify.min_coverage", true), "verify.min_coverage"));
  EXPECT_TRUE(mentions(set_error("remove.mode", 1.0), "remove.mode"));
  EXPECT_TRUE(mentions(set_error("search.scales", 1.0), "search.scales"));
  EXPECT_TRUE(mentions(set_error("prepare.viewpoint", text("here")), "prepare.viewpoint"));
  EXPECT_TRUE(mentions(set_text_error("search.sign_flips", "maybe"), "search.sign_flips"));
  EXPECT_TRUE(mentions(set_text_error("search.ring", "1.5"), "search.ring"));
  EXPECT_TRUE(mentions(set_text_error("verify.min_coverage", "lots"), "verify.min_coverage"));
  EXPECT_TRUE(mentions(set_text_error("search.scales", "1,x"), "search.scales"));
  EXPECT_TRUE(mentions(set_text_error("prepare.viewpoint", "1,2,3,4"), "prepare.viewpoint"));
}

TEST(OptionTable, UnknownKeysSuggestTheNearestOne) {
  const std::string typo = set_error("search.rnig", integer(1));
  EXPECT_TRUE(mentions(typo, "search.rnig"));
  EXPECT_TRUE(mentions(typo, "did you mean search.ring?"));
  EXPECT_TRUE(mentions(set_text_error("verify.min_coverag", "0.1"), "did you mean verify.min_coverage?"));
  // The stage may be left out or wrong: the name decides.
  EXPECT_TRUE(mentions(set_error("ring", integer(1)), "did you mean search.ring?"));
  EXPECT_TRUE(mentions(error_message([] { get_option(ReconstructOptions{}, "verify.polish_step"); }),
                       "did you mean verify.polish_steps?"));
  EXPECT_TRUE(mentions(error_message([] { option_info("solid.biuld"); }), "did you mean solid.build?"));
  // Nothing is near: no suggestion, still the key.
  const std::string far = set_error("zzzzzzzzzzzz", integer(1));
  EXPECT_TRUE(mentions(far, "zzzzzzzzzzzz"));
  EXPECT_EQ(far.find("did you mean"), std::string::npos) << far;
}

TEST(OptionTable, OptionsJsonTakesNestedFlatAndPresetKeys) {
  ReconstructOptions o;
  o.prepare.viewpoint = Eigen::Vector3f(1.0f, 2.0f, 3.0f);
  // The preset is listed last but applied first: the other keys change it.
  apply_options_json(o,
                     R"({"search": {"ring": 1, "scales": [1, 1.5]}, "verify.min_coverage": 0.2,
                         "prepare": {"viewpoint": null, "ground": "on"}, "preset": "dissertation"})",
                     "opts.json");
  EXPECT_EQ(o.preset, "dissertation");
  EXPECT_EQ(o.search.ring, 1);
  EXPECT_EQ(o.search.scales, (std::vector<double>{1.0, 1.5}));
  EXPECT_EQ(o.verify.min_coverage, 0.2);
  EXPECT_FALSE(o.prepare.viewpoint.has_value());
  EXPECT_EQ(o.prepare.ground, GroundRemoval::On);
  EXPECT_EQ(changed_options(reconstruct_preset("dissertation"), o),
            (std::vector<std::string>{"prepare.ground", "search.ring", "search.scales", "verify.min_coverage"}));

  ReconstructOptions flat;
  apply_options_json(flat, R"({"search.ring": 0, "remove.mode": "box", "verify.polish_steps": []})", "flat.json");
  EXPECT_EQ(flat.preset, "default");
  EXPECT_EQ(changed_options(ReconstructOptions{}, flat),
            (std::vector<std::string>{"search.ring", "verify.polish_steps", "remove.mode"}));
}

TEST(OptionTable, OptionsJsonErrorsNameTheFileAndTheKey) {
  const auto apply_error = [](const std::string& json) {
    ReconstructOptions o;
    return error_message([&] { apply_options_json(o, json, "opts.json"); });
  };
  const std::string nested = apply_error(R"({"search": {"rnig": 1}})");
  EXPECT_TRUE(mentions(nested, "opts.json"));
  EXPECT_TRUE(mentions(nested, "search.rnig"));
  EXPECT_TRUE(mentions(nested, "search.ring"));
  const std::string value = apply_error(R"({"search.ring": "two"})");
  EXPECT_TRUE(mentions(value, "opts.json"));
  EXPECT_TRUE(mentions(value, "search.ring"));
  EXPECT_TRUE(mentions(apply_error(R"({"search.scales": [1, "x"]})"), "search.scales"));
  const std::string preset = apply_error(R"({"preset": "fast"})");
  EXPECT_TRUE(mentions(preset, "fast"));
  EXPECT_TRUE(mentions(preset, "default, dissertation"));
  EXPECT_TRUE(mentions(apply_error("[1, 2]"), "opts.json"));
  EXPECT_TRUE(mentions(apply_error("{\"search\": "), "opts.json"));
}

TEST(OptionTable, ChangedOptionsListsExactlyTheChangedKeysInTableOrder) {
  const ReconstructOptions a;
  EXPECT_TRUE(changed_options(a, a).empty());
  ReconstructOptions b = a;
  b.remove.mode = RemovalMode::BoundingBox;
  b.templates.analysis.omega = 3;
  b.search.ring = 1;
  const std::vector<std::string> expected{"templates.omega", "search.ring", "remove.mode"};
  EXPECT_EQ(changed_options(a, b), expected);
  EXPECT_EQ(changed_options(b, a), expected);
  // A field set to the value it had is no change.
  b.search.ring = a.search.ring;
  EXPECT_EQ(changed_options(a, b), (std::vector<std::string>{"templates.omega", "remove.mode"}));
}

TEST(OptionTable, DissertationPresetChangesExactlyTheFieldsItsCodeSets) {
  const ReconstructOptions d = reconstruct_preset("dissertation");
  EXPECT_EQ(d.preset, "dissertation");
  // By hand from dissertation_preset() in reconstruct_options.cpp.
  const std::set<std::string> expected{"prepare.noise",
                                       "prepare.sparse_normal_points",
                                       "prepare.use_viewpoint",
                                       "prepare.max_patch_points",
                                       "prepare.ground",
                                       "search.normal_weight",
                                       "search.sign_flips",
                                       "search.search_alignments",
                                       "search.tolerance_floor",
                                       "search.idle_steps",
                                       "search.repeat_distance_fraction",
                                       "structure.coarse_icp_iterations",
                                       "structure.precheck_fraction",
                                       "verify.min_purity",
                                       "verify.polish_steps",
                                       "compete.seeds",
                                       "compete.point_pairs",
                                       "sweep.enabled",
                                       "remove.mode",
                                       "solid.mesh",
                                       "solid.mls",
                                       "solid.thin_fraction"};
  const std::vector<std::string> changed = changed_options(ReconstructOptions{}, d);
  EXPECT_EQ(std::set<std::string>(changed.begin(), changed.end()), expected);
  EXPECT_EQ(get_option(d, "prepare.noise"), OptionValue(0.0));
  EXPECT_EQ(get_option(d, "prepare.ground"), text("off"));
  EXPECT_EQ(get_option(d, "search.tolerance_floor"), OptionValue(0.5));
  EXPECT_EQ(get_option(d, "search.idle_steps"), OptionValue(std::int64_t{0}));
  EXPECT_EQ(get_option(d, "verify.polish_steps"), list({}));
  EXPECT_EQ(get_option(d, "remove.mode"), text("box"));
  EXPECT_EQ(get_option(d, "solid.mesh"), text("samples"));
  EXPECT_EQ(get_option(d, "solid.mls"), OptionValue(true));
  EXPECT_EQ(get_option(d, "solid.thin_fraction"), OptionValue(0.1));
  EXPECT_NO_THROW(check_options(d));
}

TEST(OptionTable, UnknownPresetNamesTheKnownOnes) {
  EXPECT_EQ(preset_names(), (std::vector<std::string>{"default", "dissertation"}));
  for (const std::string& name : preset_names()) EXPECT_FALSE(preset_description(name).empty()) << name;
  const std::string message = error_message([] { reconstruct_preset("fast"); });
  EXPECT_TRUE(mentions(message, "'fast'"));
  EXPECT_TRUE(mentions(message, "default, dissertation"));
  EXPECT_TRUE(mentions(error_message([] { preset_description("fast"); }), "'fast'"));
}

TEST(OptionTable, CheckOptionsRejectsARingBeyondTheStoredRings) {
  ReconstructOptions o;
  EXPECT_NO_THROW(check_options(o));
  o.templates.analysis.max_ring = 1;
  o.search.ring = 2;
  const std::string message = error_message([&] { check_options(o); });
  EXPECT_TRUE(mentions(message, "search.ring"));
  EXPECT_TRUE(mentions(message, "templates.max_ring"));
  o.search.ring = 1;
  EXPECT_NO_THROW(check_options(o));
  // A field set out of its range in the struct itself is caught too.
  o.verify.min_coverage = 1.5;
  EXPECT_TRUE(mentions(error_message([&] { check_options(o); }), "verify.min_coverage"));
  o.verify.min_coverage = 0.5;
  o.search.scales.clear();
  EXPECT_TRUE(mentions(error_message([&] { check_options(o); }), "search.scales"));
}

}  // namespace
}  // namespace infermod
