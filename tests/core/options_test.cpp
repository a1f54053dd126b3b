#include "rrr/core/options.h"

#include <gtest/gtest.h>

#include "rrr/core/error.h"
#include "rrr/core/log.h"

namespace rrr {
namespace {

struct BankOptions {
  double novelty_threshold = 0.98;  // admit when the max cosine to the bank is below this
  int max_keyframes = 100;          // capacity
  void Visit(OptionVisitor& v) {
    v.Field("novelty_threshold", novelty_threshold, "admission threshold");
    v.Field("max_keyframes", max_keyframes, "capacity");
  }
};

struct StreamOptions {
  std::string mode = "stream";
  bool gate = true;
  int64_t seed = 7;
  std::vector<int> out_layers = {11, 15, 19, 23};
  std::vector<double> weights = {0.5};
  std::vector<std::string> names = {"a"};
  BankOptions bank;
  void Visit(OptionVisitor& v) {
    v.Field("mode", mode, "stream | full");
    v.Field("gate", gate, "outlier gate on");
    v.Field("seed", seed, "random seed");
    v.Field("out_layers", out_layers, "taps");
    v.Field("weights", weights, "weights");
    v.Field("names", names, "names");
    v.Section("bank", bank, "keyframe bank");
  }
  void Check() const { RequireOneOf(mode, {"stream", "full"}, "mode"); }
};

TEST(Options, YamlOverridesNestedFields) {
  StreamOptions o;
  ApplyYamlText(VisitOf(o), "mode: full\nbank:\n  novelty_threshold: 0.9\nout_layers: [1, 2]\n", "test.yaml");
  EXPECT_EQ(o.mode, "full");
  EXPECT_DOUBLE_EQ(o.bank.novelty_threshold, 0.9);
  EXPECT_EQ(o.bank.max_keyframes, 100);  // untouched default
  EXPECT_EQ(o.out_layers, (std::vector<int>{1, 2}));
}

TEST(Options, UnknownKeyIsAnErrorNamingTheDottedKey) {
  StreamOptions o;
  try {
    ApplyYamlText(VisitOf(o), "bank:\n  novelty_treshold: 0.9\n", "test.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "test.yaml");
    EXPECT_EQ(e.location(), "bank.novelty_treshold");
    EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos);
  }
}

// A YAML key that is itself a mapping or a list cannot name an option (tests/fuzz/corpus/options/
// finding_mapping_key.yaml: yaml-cpp's conversion exception escaped before).
TEST(Options, ComplexYamlKeyIsAnInputError) {
  StreamOptions o;
  for (const std::string text : {"bank:\n  ? {a: 1}\n  : 2\n", "? [1, 2]\n: 3\n"}) {
    try {
      ApplyYamlText(VisitOf(o), text, "test.yaml");
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "test.yaml");
      EXPECT_NE(std::string(e.what()).find("a key that is"), std::string::npos) << e.what();
    }
  }
}

TEST(Options, WrongTypeIsAnErrorNamingTheKey) {
  StreamOptions o;
  EXPECT_THROW(ApplyYamlText(VisitOf(o), "bank: {max_keyframes: 1.5}", "t.yaml"), InputError);
  EXPECT_THROW(ApplyYamlText(VisitOf(o), "gate: maybe", "t.yaml"), InputError);
  EXPECT_THROW(ApplyYamlText(VisitOf(o), "bank: 3", "t.yaml"), InputError);
  EXPECT_THROW(ApplyYamlText(VisitOf(o), "out_layers: 3", "t.yaml"), InputError);
  EXPECT_THROW(ApplyYamlText(VisitOf(o), "mode: [a]", "t.yaml"), InputError);
  try {
    ApplyYamlText(VisitOf(o), "seed: abc", "t.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "seed");
    EXPECT_EQ(e.expected(), "an integer");
  }
}

TEST(Options, MalformedYamlNamesTheLine) {
  StreamOptions o;
  try {
    ApplyYamlText(VisitOf(o), "mode: full\nbank: [\n", "t.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "t.yaml");
    EXPECT_NE(e.location().find("line"), std::string::npos);
  }
}

TEST(Options, DottedOverrides) {
  StreamOptions o;
  ApplyOverrides(VisitOf(o), {"bank.max_keyframes=12", "gate=false", "names=[x, y]", "mode=full"});
  EXPECT_EQ(o.bank.max_keyframes, 12);
  EXPECT_FALSE(o.gate);
  EXPECT_EQ(o.names, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(o.mode, "full");
  EXPECT_THROW(ApplyOverrides(VisitOf(o), {"bank.nope=1"}), InputError);
  EXPECT_THROW(ApplyOverrides(VisitOf(o), {"no_equals_sign"}), InputError);
  EXPECT_THROW(ApplyOverrides(VisitOf(o), {"bank.max_keyframes=ten"}), InputError);
}

TEST(Options, YamlRoundTripPreservesEveryValue) {
  StreamOptions a;
  a.mode = "full";
  a.bank.novelty_threshold = 0.1 + 0.2;  // not exactly representable in short decimal
  a.seed = 1234567890123LL;
  a.weights = {1.0 / 3.0, 2.5};
  const std::string yaml = ToYaml(a);
  StreamOptions b;
  ApplyYamlText(VisitOf(b), yaml, "roundtrip");
  EXPECT_EQ(b.mode, a.mode);
  EXPECT_EQ(b.bank.novelty_threshold, a.bank.novelty_threshold);
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_EQ(b.weights, a.weights);
  EXPECT_EQ(ToYaml(b), yaml);
}

TEST(Options, ListOptionsGivesDottedNamesTypesAndDocs) {
  StreamOptions o;
  const auto list = ListOptions(VisitOf(o));
  ASSERT_EQ(list.size(), 8u);
  EXPECT_EQ(list[6].name, "bank.novelty_threshold");
  EXPECT_EQ(list[6].type, "double");
  EXPECT_EQ(list[6].doc, "admission threshold");
  EXPECT_EQ(list[3].value, "[11, 15, 19, 23]");
}

struct PoolOptions {
  std::string label = "default";
  std::vector<BankOptions> banks;
  void Visit(OptionVisitor& v) {
    v.Field("label", label, "label");
    v.SectionList("banks", banks, "one entry per bank");
  }
};

TEST(Options, ListOfSectionsFromYamlReplacesTheListAndResetsItems) {
  PoolOptions o;
  o.banks.resize(3);
  o.banks[0].max_keyframes = 5;
  ApplyYamlText(VisitOf(o), "banks:\n  - {novelty_threshold: 0.5}\n  - {max_keyframes: 7}\n", "test.yaml");
  ASSERT_EQ(o.banks.size(), 2u);
  EXPECT_EQ(o.banks[0].novelty_threshold, 0.5);
  EXPECT_EQ(o.banks[0].max_keyframes, 100);  // reset to the default, not the old 5
  EXPECT_EQ(o.banks[1].max_keyframes, 7);
  // A file without the key leaves the list alone.
  ApplyYamlText(VisitOf(o), "label: x\n", "test.yaml");
  EXPECT_EQ(o.banks.size(), 2u);
  // Items are addressed as name[i] in overrides, listings and the resolved YAML.
  SetOption(VisitOf(o), "banks[1].novelty_threshold", "0.25");
  EXPECT_EQ(o.banks[1].novelty_threshold, 0.25);
  const auto list = ListOptions(VisitOf(o));
  ASSERT_EQ(list.size(), 5u);
  EXPECT_EQ(list[3].name, "banks[1].novelty_threshold");
  PoolOptions round;
  ApplyYamlText(VisitOf(round), ToYaml(o), "roundtrip");
  ASSERT_EQ(round.banks.size(), 2u);
  EXPECT_EQ(round.banks[1].novelty_threshold, 0.25);
  EXPECT_EQ(round.banks[1].max_keyframes, 7);
  EXPECT_EQ(ToYaml(round), ToYaml(o));
  PoolOptions empty;
  PoolOptions empty_round;
  empty_round.banks.resize(1);
  ApplyYamlText(VisitOf(empty_round), ToYaml(empty), "roundtrip");
  EXPECT_TRUE(empty_round.banks.empty());
}

TEST(Options, ListOfSectionsErrorsNameTheItem) {
  PoolOptions o;
  auto message = [&](const std::string& yaml) {
    try {
      ApplyYamlText(VisitOf(o), yaml, "pool.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("banks:\n  - {max_keyframes: 3}\n  - {capacity: 4}\n").find("banks[1].capacity"),
            std::string::npos);
  EXPECT_NE(message("banks:\n  - {max_keyframes: many}\n").find("banks[0].max_keyframes"), std::string::npos);
  EXPECT_NE(message("banks: {max_keyframes: 3}\n").find("a list of mappings"), std::string::npos);
  EXPECT_NE(message("banks:\n  - 3\n").find("banks[0]"), std::string::npos);
  EXPECT_THROW(SetOption(VisitOf(o), "banks[5].max_keyframes", "1"), InputError);
}

TEST(Options, CheckRejectsBadChoice) {
  StreamOptions o;
  o.mode = "offline";
  EXPECT_THROW(o.Check(), InputError);
}

TEST(Log, LevelsParseAndGate) {
  EXPECT_EQ(ParseLogLevel("warning"), LogLevel::kWarning);
  EXPECT_THROW(ParseLogLevel("loud"), InputError);
  const LogLevel saved = GetLogLevel();
  SetLogLevel(LogLevel::kError);
  EXPECT_FALSE(LogEnabled(LogLevel::kInfo));
  EXPECT_TRUE(LogEnabled(LogLevel::kError));
  int evaluated = 0;
  RRR_LOG(kInfo) << (++evaluated);  // must not evaluate its arguments when disabled
  EXPECT_EQ(evaluated, 0);
  SetLogLevel(saved);
}

}  // namespace
}  // namespace rrr
