#include "config/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace cncfnn::config {
namespace {

enum class Kind { kFnn, kPi };

// Runs `body` on a document and returns the ConfigError text ("" if none).
template <class Body>
std::string load_error(const std::string& text, Body body) {
  try {
    YamlReader reader = YamlReader::from_string(text, "t.yaml");
    ConfigNode root = reader.root();
    body(root);
    reader.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlReader, ReadsTypedValuesFromAValidFile) {
  YamlReader reader = YamlReader::from_string(
      "cut:\n  spindle_rpm: 1200\n  feed_mm_per_min: 60.5\n  enabled: true\n  name: ti\n"
      "controller: pi\nlist: [1, 2.5, 3]\n",
      "t.yaml");
  ConfigNode root = reader.root();
  ConfigNode cut = root.child("cut");
  EXPECT_EQ(cut.get<int>("spindle_rpm", 1, 40000), 1200);
  EXPECT_DOUBLE_EQ(cut.get<double>("feed_mm_per_min", 0.0, 1000.0), 60.5);
  EXPECT_TRUE(cut.get<bool>("enabled"));
  EXPECT_EQ(cut.get<std::string>("name"), "ti");
  EXPECT_EQ(root.get_enum<Kind>("controller", {{"fnn", Kind::kFnn}, {"pi", Kind::kPi}}), Kind::kPi);
  EXPECT_EQ(root.get_doubles("list", 0.0, 10.0, 1, 5), (std::vector<double>{1.0, 2.5, 3.0}));
  EXPECT_EQ(cut.path(), "cut");
  EXPECT_NO_THROW(reader.finish());
}

TEST(YamlReader, OutOfRangeValueNamesFileLineColumnKeyValueAndRange) {
  const std::string e = load_error("cut:\n  spindle_rpm: -5\n", [](ConfigNode& r) {
    (void)r.child("cut").get<double>("spindle_rpm", 1.0, 40000.0);
  });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:2:16: cut.spindle_rpm = -5: must be in [1, 40000]");
}

TEST(YamlReader, OpenIntervalIsPrintedWithParenthesis) {
  const std::string e = load_error("mu: 0\n", [](ConfigNode& r) { (void)r.get<double>("mu", Range::open_closed(0, 1)); });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:1:5: mu = 0: must be in (0, 1]");
}

TEST(YamlReader, MissingKeyIsReportedAtItsMapping) {
  const std::string e = load_error("cut:\n  other: 1\n", [](ConfigNode& r) {
    ConfigNode c = r.child("cut");
    (void)c.get<double>("other", 0.0, 2.0);
    (void)c.get<double>("spindle_rpm", 1.0, 40000.0);
  });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:2:3: cut.spindle_rpm: missing required key (a number in [1, 40000])");
}

TEST(YamlReader, UnknownKeyListsTheKnownKeys) {
  const std::string e = load_error("cut:\n  spindle_rpm: 1200\n  spindel_rpm: 3\n", [](ConfigNode& r) {
    (void)r.child("cut").get<double>("spindle_rpm", 1.0, 40000.0);
  });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:3:3: cut.spindel_rpm: unknown key (known here: spindle_rpm)");
}

TEST(YamlReader, WrongTypesAreRejectedWithTheExpectedType) {
  const std::string e = load_error("a: abc\nb: 1.5\nc: yes\nd: fzzy\ne: [1]\nf: 3\n", [](ConfigNode& r) {
    (void)r.get<double>("a", 0.0, 1.0);
    (void)r.get<int>("b", 0, 10);
    (void)r.get<bool>("c");
    (void)r.get_enum<Kind>("d", {{"fnn", Kind::kFnn}, {"pi", Kind::kPi}});
    (void)r.get<double>("e", 0.0, 1.0);
    (void)r.child("f");
  });
  EXPECT_EQ(e,
            "6 problems in t.yaml:\n"
            "  t.yaml:1:4: a = abc: must be a number in [0, 1]\n"
            "  t.yaml:2:4: b = 1.5: must be an integer in [0, 10]\n"
            "  t.yaml:3:4: c = yes: must be true or false\n"
            "  t.yaml:4:4: d = fzzy: must be one of {fnn, pi}\n"
            "  t.yaml:5:4: e = <sequence>: must be a number in [0, 1]\n"
            "  t.yaml:6:4: f = 3: must be a mapping");
}

TEST(YamlReader, EveryProblemIsGatheredInFileOrder) {
  const std::string e = load_error("z: 1\nx: 100\ny: -1\n", [](ConfigNode& r) {
    (void)r.get<double>("y", 0.0, 1.0);
    (void)r.get<double>("x", 0.0, 1.0);
    (void)r.get<double>("w", 0.0, 1.0);
  });
  EXPECT_EQ(e,
            "4 problems in t.yaml:\n"
            "  t.yaml:1:1: w: missing required key (a number in [0, 1])\n"
            "  t.yaml:1:1: z: unknown key (known here: w, x, y)\n"
            "  t.yaml:2:4: x = 100: must be in [0, 1]\n"
            "  t.yaml:3:4: y = -1: must be in [0, 1]");
}

TEST(YamlReader, MissingSectionIsOneProblemNotOnePerKey) {
  const std::string e = load_error("a: 1\n", [](ConfigNode& r) {
    (void)r.get<double>("a", 0.0, 1.0);
    ConfigNode c = r.child("cut");
    EXPECT_FALSE(c.valid());
    (void)c.get<double>("x", 0.0, 1.0);
    (void)c.get<double>("y", 0.0, 1.0);
  });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:1:1: cut: missing required key (a mapping)");
}

TEST(YamlReader, DuplicateKeyIsRejectedAtLoad) {
  try {
    (void)YamlReader::from_string("cut:\n  a: 1\n  b: 2\n  a: 3\n", "t.yaml");
    FAIL() << "duplicate key accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "1 problem in t.yaml:\n  t.yaml:4:3: cut.a: duplicate key (first defined at line 2)");
  }
}

TEST(YamlReader, DuplicateKeyInsideASequenceElementNamesTheIndex) {
  try {
    (void)YamlReader::from_string("segs:\n  - a: 1\n  - a: 2\n    a: 3\n", "t.yaml");
    FAIL() << "duplicate key accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "1 problem in t.yaml:\n  t.yaml:4:5: segs[1].a: duplicate key (first defined at line 3)");
  }
}

TEST(YamlReader, SameKeyInDifferentMappingsIsNotADuplicate) {
  EXPECT_NO_THROW((void)YamlReader::from_string("a:\n  x: 1\nb:\n  x: 2\nl: [{x: 1}, {x: 2}]\n", "t.yaml"));
}

TEST(YamlReader, UnterminatedQuoteAtEndOfFileIsRejected) {
  try {
    (void)YamlReader::from_string("name: ok\nmaterial: \"Ti6Al4V\n", "t.yaml");
    FAIL() << "unterminated quote accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "1 problem in t.yaml:\n  t.yaml:2:11: material: unterminated quoted string (no closing \" before "
                 "end of file)");
  }
}

TEST(YamlReader, ClosedQuotesWithEscapesAreAccepted) {
  YamlReader r = YamlReader::from_string("a: \"x \\\" y\"\nb: 'it''s'\n", "t.yaml");
  ConfigNode root = r.root();
  EXPECT_EQ(root.get<std::string>("a"), "x \" y");
  EXPECT_EQ(root.get<std::string>("b"), "it's");
  EXPECT_NO_THROW(r.finish());
}

TEST(YamlReader, SyntaxErrorCarriesFileAndPosition) {
  try {
    (void)YamlReader::from_string("a: [1, 2\nb: 3\n", "t.yaml");
    FAIL() << "syntax error accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("1 problem in t.yaml:\n  t.yaml:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
}

TEST(YamlReader, TopLevelMustBeAMapping) {
  EXPECT_THROW((void)YamlReader::from_string("- 1\n- 2\n", "t.yaml"), ConfigError);
}

TEST(YamlReader, UnreadableFileIsAConfigError) {
  try {
    (void)YamlReader::from_file("/nonexistent/x.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "1 problem in /nonexistent/x.yaml:\n  /nonexistent/x.yaml: cannot open file for reading");
  }
}

TEST(YamlReader, FromFileReportsTheFilePath) {
  const std::string path = testing::TempDir() + "yaml_reader_test.yaml";
  {
    std::ofstream out(path);
    out << "k: 7\n";
  }
  try {
    YamlReader r = YamlReader::from_file(path);
    (void)r.root().get<int>("k", 0, 5);
    r.finish();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "1 problem in " + path + ":\n  " + path + ":1:4: k = 7: must be in [0, 5]");
  }
  std::remove(path.c_str());
}

TEST(YamlReader, SequenceOfMappingsGivesIndexedPaths) {
  const std::string e = load_error("segs:\n  - len_mm: 1\n  - len_mm: -2\n", [](ConfigNode& r) {
    for (ConfigNode& s : r.children("segs", 1, 10)) (void)s.get<double>("len_mm", 0.0, 10.0);
  });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:3:13: segs[1].len_mm = -2: must be in [0, 10]");
}

TEST(YamlReader, UnknownKeyInSequenceElementIsReported) {
  const std::string e = load_error("segs:\n  - len_mm: 1\n    lenn: 2\n", [](ConfigNode& r) {
    for (ConfigNode& s : r.children("segs", 1, 10)) (void)s.get<double>("len_mm", 0.0, 10.0);
  });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:3:5: segs[0].lenn: unknown key (known here: len_mm)");
}

TEST(YamlReader, ListCountOutsideBoundsIsReported) {
  const std::string e = load_error("l: []\n", [](ConfigNode& r) { (void)r.get_doubles("l", 0.0, 1.0, 1, 4); });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:1:4: l: must have 1 to 4 entries, has 0");
}

TEST(YamlReader, OptionalValuesUseFallbackWhenAbsentButAreStillChecked) {
  const std::string e = load_error("b: 9\n", [](ConfigNode& r) {
    EXPECT_EQ(r.get_or<int>("a", 3, 0, 5), 3);
    (void)r.get_or<int>("b", 3, 0, 5);
    EXPECT_TRUE(r.get_bool_or("c", true));
  });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:1:4: b = 9: must be in [0, 5]");
}

TEST(YamlReader, CustomCrossFieldProblemIsPositioned) {
  const std::string e = load_error("lo: 5\nhi: 3\n", [](ConfigNode& r) {
    const double lo = r.get<double>("lo", 0.0, 10.0);
    const double hi = r.get<double>("hi", 0.0, 10.0);
    if (hi < lo) r.fail("hi", "must be >= lo (5)");
  });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:2:5: hi = 3: must be >= lo (5)");
}

TEST(YamlReader, NonFiniteNumbersAreRejected) {
  const std::string e = load_error("a: .nan\nb: nan\n", [](ConfigNode& r) {
    (void)r.get<double>("a", -1e9, 1e9);
    (void)r.get<double>("b", -1e9, 1e9);
  });
  EXPECT_EQ(e,
            "2 problems in t.yaml:\n  t.yaml:1:4: a = .nan: must be a number in [-1e+09, 1e+09]\n"
            "  t.yaml:2:4: b = nan: must be a number in [-1e+09, 1e+09]");
}

TEST(YamlReader, FormatNumberIsShortestRoundTrip) {
  EXPECT_EQ(format_number(750.0), "750");
  EXPECT_EQ(format_number(0.015), "0.015");
  EXPECT_EQ(format_number(1e-6), "1e-06");
}

}  // namespace
}  // namespace cncfnn::config

namespace cncfnn::config {
namespace {

TEST(YamlReader, GetChoiceGivesTheIndexOrMinusOneWithAProblem) {
  const std::string e = load_error("a: down\nb: sideways\n", [](ConfigNode& r) {
    EXPECT_EQ(r.get_choice("a", {"up", "down"}), 1);
    EXPECT_EQ(r.get_choice("b", {"up", "down"}), -1);
  });
  EXPECT_EQ(e, "1 problem in t.yaml:\n  t.yaml:2:4: b = sideways: must be one of {up, down}");
}

TEST(YamlReader, GetChoicesTakesOneNameForAllOrAListOfExactlyCountNames) {
  const std::string ok = load_error("a: down\nb: [up, down, up]\n", [](ConfigNode& r) {
    EXPECT_EQ(r.get_choices("a", {"up", "down"}, 3, "x, y, z"), (std::vector<int>{1, 1, 1}));
    EXPECT_EQ(r.get_choices("b", {"up", "down"}, 3, "x, y, z"), (std::vector<int>{0, 1, 0}));
  });
  EXPECT_EQ(ok, "");
  const std::string e = load_error("a: [up]\nb: [up, left, down]\nc: {x: up}\n", [](ConfigNode& r) {
    EXPECT_TRUE(r.get_choices("a", {"up", "down"}, 3, "x, y, z").empty());
    EXPECT_TRUE(r.get_choices("b", {"up", "down"}, 3, "x, y, z").empty());
    EXPECT_TRUE(r.get_choices("c", {"up", "down"}, 3, "x, y, z").empty());
    EXPECT_TRUE(r.get_choices("d", {"up", "down"}, 3, "x, y, z").empty());
  });
  EXPECT_EQ(e,
            "4 problems in t.yaml:\n"
            "  t.yaml:1:1: d: missing required key (one of {up, down} or a list of 3 of them (x, y, z))\n"
            "  t.yaml:1:4: a = [up]: must be one of {up, down} or a list of 3 of them (x, y, z)\n"
            "  t.yaml:2:9: b[1] = left: must be one of {up, down}\n"
            "  t.yaml:3:4: c = <mapping>: must be one of {up, down} or a list of 3 of them (x, y, z)");
}

}  // namespace
}  // namespace cncfnn::config
