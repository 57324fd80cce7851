// Model text parsing never lets anything but ModelFormatError out, and every
// error names the source and line: the inputs that once reached a library's
// exception (libFuzzer), and every line of a valid model mutated in the ways a
// damaged or hand-edited file is.
#include "core/fnn_model_text.hpp"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/fnn_feed_controller.hpp"

namespace cncfnn::core {
namespace {

using ::testing::HasSubstr;

std::string read_input(const std::string& name) {
  std::ifstream in(std::string(CNCFNN_SOURCE_DIR) + "/tests/core/model_inputs/" + name, std::ios::binary);
  EXPECT_TRUE(in) << name;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A model with learned parameters, learner state and covariance.
FnnModel learned_model(const FnnFeedControllerConfig& config = {}) {
  FnnFeedController ctl(config);
  double ov = 100, f = 0;
  for (int k = 0; k < 400; ++k) {
    f += 0.2 * (7.5 * ov * (k < 200 ? 1.0 : 1.3) - f);
    FeedControlInput in{f, 750.0, ov, 0.008, true};
    ov = ctl.step(in).override_pct;
  }
  return ctl.model();
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t end = text.find('\n', pos);
    lines.push_back(text.substr(pos, end - pos));
    pos = end + 1;
  }
  return lines;
}

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

std::string join(const std::vector<std::string>& words) {
  std::string s;
  for (std::size_t i = 0; i < words.size(); ++i) s += (i == 0 ? "" : " ") + words[i];
  return s;
}

/// The lines before the checksum line, then a checksum line that fits them:
/// a file whose damage the checksum does not catch (edited, then re-summed).
std::string with_checksum(const std::vector<std::string>& body) {
  std::string s;
  for (const auto& l : body) s += l + "\n";
  std::array<char, 16> hex{};
  std::snprintf(hex.data(), hex.size(), "%08x", crc32(s));
  return s + "crc32 " + hex.data() + "\n";
}

/// What parsing `text` did, for the report: "" when it loaded or failed with a
/// ModelFormatError naming "src:LINE: "; else what went wrong.
std::string parse_problem(const std::string& text) {
  try {
    (void)model_from_text(text, "src");
    return "";
  } catch (const ModelFormatError& e) {
    const std::string what = e.what();
    const std::size_t digits = what.find_first_not_of("0123456789", 4);
    if (what.rfind("src:", 0) == 0 && digits > 4 && digits != std::string::npos &&
        what.compare(digits, 2, ": ") == 0 && what.size() > digits + 2) {
      return "";
    }
    return std::string("ModelFormatError without a line: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("not a ModelFormatError: ") + e.what();
  }
}

// libFuzzer's input: a 'sigma' line without its index made the parser index
// past its words (std::out_of_range "vector::_M_range_check").
TEST(ModelText, FuzzerInputWithABareSigmaLineIsAFormatErrorNamingTheLine) {
  const std::string text = read_input("fuzz_crash_out_of_range.fnn");
  ASSERT_GT(text.size(), 1000u);
  try {
    (void)model_from_text(text, "fuzz.fnn");
    FAIL() << "loaded";
  } catch (const ModelFormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("fuzz.fnn:7: 'sigma' has no input index"));
  }
}

TEST(ModelText, ALineWithoutItsIndexIsAFormatErrorNamingTheLine) {
  try {
    (void)model_from_text(read_input("line_without_index.fnn"), "m.fnn");
    FAIL() << "loaded";
  } catch (const ModelFormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.fnn:4: 'centre' has no input index"));
  }
}

// Every kind of line reduced to its key, a word dropped or replaced by
// garbage, an out-of-range, non-finite, negative or binary value; lines
// dropped or repeated. The checksum is recomputed so that parsing goes on
// to the values and the model's validation.
TEST(ModelText, EveryMutationOfEveryLineLoadsOrNamesItsLine) {
  FnnFeedControllerConfig mixed;
  mixed.membership = InputMemberships::per_input({MembershipKind::kGaussian, MembershipKind::kFnn5});
  const std::vector<std::string> values = {"x",   "1e400", "-1e400", "1e-400", "4.9e-324", "nan", "-inf",
                                           "-1",  "0",     "7",      "99999999999999999999999", "\xff\xfe",
                                           "0x1", "+1",    "1,5"};
  std::vector<std::string> problems;
  int parsed = 0;
  auto check = [&](const std::string& text, const std::string& what) {
    ++parsed;
    const std::string p = parse_problem(text);
    if (!p.empty()) problems.push_back(what + ": " + p);
  };
  // Without covariance every line is mutated; with it (a text 15 times the
  // size) only the covariance lines.
  std::vector<FnnModel> models = {learned_model(), learned_model(mixed)};
  for (std::size_t i = 0; i < 2; ++i) {
    models.push_back(models[i]);
    models.back().covariance.clear();
  }
  for (const FnnModel& model : models) {
    std::vector<std::string> body = split_lines(model_to_text(model));
    ASSERT_EQ(body.back().rfind("crc32 ", 0), 0u);
    body.pop_back();
    ASSERT_EQ(parse_problem(with_checksum(body)), "");
    for (std::size_t l = 0; l < body.size(); ++l) {
      const std::vector<std::string> words = split_words(body[l]);
      if (!model.covariance.empty() && words[0] != "covariance") continue;
      // Covariance rows are alike: the first two and the last suffice.
      if (words[0] == "covariance" && body[l - 2].rfind("covariance ", 0) == 0 && l + 1 < body.size()) continue;
      const std::string where = "line " + std::to_string(l + 1) + " '" + words[0] + "'";
      auto mutated = [&](const std::string& line) {
        std::vector<std::string> b = body;
        b[l] = line;
        return with_checksum(b);
      };
      check(mutated(words[0]), where + " key only");
      {
        std::vector<std::string> b = body;
        b.erase(b.begin() + static_cast<long>(l));
        check(with_checksum(b), where + " dropped");
        b = body;
        b.insert(b.begin() + static_cast<long>(l), body[l]);
        check(with_checksum(b), where + " repeated");
      }
      // The key, the index words and the last value (rows are long).
      const std::vector<std::size_t> positions = {0, 1, 2, 3, words.size() - 1};
      for (const std::size_t i : positions) {
        if (i >= words.size()) continue;
        std::vector<std::string> w = words;
        w.erase(w.begin() + static_cast<long>(i));
        check(mutated(join(w)), where + " word " + std::to_string(i) + " dropped");
        for (const auto& v : values) {
          w = words;
          w[i] = v;
          check(mutated(join(w)), where + " word " + std::to_string(i) + " = " + v);
        }
      }
    }
  }
  EXPECT_GT(parsed, 1500);
  for (std::size_t i = 0; i < problems.size() && i < 20; ++i) ADD_FAILURE() << problems[i];
  EXPECT_EQ(problems.size(), 0u) << "of " << parsed << " mutated files";
}

// The learner's filtered cost drives the phase changes: NaN keeps the learner
// in EBP for ever (no comparison is true), so a file with it is rejected at its line.
TEST(ModelText, NonFiniteOrNegativeLearnerCostIsRejectedAtItsLine) {
  std::vector<std::string> body = split_lines(model_to_text(learned_model()));
  body.pop_back();
  std::size_t l = 0;
  while (body[l].rfind("learner ", 0) != 0) ++l;
  const std::string line = ":" + std::to_string(l + 1) + ": ";
  for (const char* v : {"nan", "inf", "-inf", "-0.5"}) {
    std::vector<std::string> w = split_words(body[l]);
    w[2] = v;
    std::vector<std::string> b = body;
    b[l] = join(w);
    try {
      (void)model_from_text(with_checksum(b), "m.txt");
      ADD_FAILURE() << "loaded cost_filtered " << v;
    } catch (const ModelFormatError& e) {
      EXPECT_THAT(e.what(), HasSubstr("m.txt" + line + "learner cost_filtered = " + v + ": must be finite and >= 0"));
    }
  }
}

TEST(ModelText, NonFiniteValuesAreRejectedAtTheirLineNamingTheField) {
  std::vector<std::string> body = split_lines(model_to_text(learned_model()));
  body.pop_back();
  for (const std::string key : {"wa", "centre", "sigma", "wf", "we", "we_initial", "covariance"}) {
    std::size_t l = 0;
    while (body[l].rfind(key + " ", 0) != 0) ++l;
    std::vector<std::string> w = split_words(body[l]);
    w.back() = "nan";
    std::vector<std::string> b = body;
    b[l] = join(w);
    try {
      (void)model_from_text(with_checksum(b), "m.txt");
      ADD_FAILURE() << "loaded a nan in " << key;
    } catch (const ModelFormatError& e) {
      EXPECT_THAT(e.what(), HasSubstr("m.txt:" + std::to_string(l + 1) + ": '" + key + "'"));
      EXPECT_THAT(e.what(), HasSubstr("= nan: must be finite"));
    }
  }
}

// Subnormal values are numbers (the learner can make them); one below the
// smallest subnormal or above the largest double is out of range.
TEST(ModelText, SubnormalValuesLoadAndOutOfRangeOnesAreNamed) {
  std::vector<std::string> body = split_lines(model_to_text(learned_model()));
  body.pop_back();
  std::size_t l = 0;
  while (body[l].rfind("we 0 ", 0) != 0) ++l;
  std::vector<std::string> w = split_words(body[l]);
  w.back() = "4.9406564584124654e-324";
  std::vector<std::string> b = body;
  b[l] = join(w);
  const FnnModel m = model_from_text(with_checksum(b), "m.txt");
  EXPECT_EQ(m.params.we(0, 48), std::numeric_limits<double>::denorm_min());
  w.back() = "1e400";
  b[l] = join(w);
  try {
    (void)model_from_text(with_checksum(b), "m.txt");
    ADD_FAILURE() << "loaded 1e400";
  } catch (const ModelFormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.txt:" + std::to_string(l + 1) + ": '1e400' is out of the range of a double"));
  }
}

TEST(ModelText, BinaryBytesInAMessageAreEscaped) {
  std::vector<std::string> body = split_lines(model_to_text(learned_model()));
  body.pop_back();
  body[1] = "shape 2 7 1 m\xffin gaussian,gaussian";
  try {
    (void)model_from_text(with_checksum(body), "m.txt");
    ADD_FAILURE() << "loaded";
  } catch (const ModelFormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.txt:2: unknown t-norm 'm\\xffin' (allowed: min, product)"));
  }
}

}  // namespace
}  // namespace cncfnn::core
