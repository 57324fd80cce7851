// Model files: exact round trip, and every bad file gives an error naming the
// file and the problem while the previous file stays intact.
#include "config/model_store.hpp"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/fnn_feed_controller.hpp"
#include "core/fnn_model_text.hpp"

namespace cncfnn::config {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ModelStore : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cncfnn-model-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A model with learned parameters and covariance, not just the defaults.
  static core::FnnModel learned_model(const core::FnnFeedControllerConfig& config = {}) {
    core::FnnFeedController ctl(config);
    double ov = 100, f = 0;
    for (int k = 0; k < 400; ++k) {
      f += 0.2 * (7.5 * ov * (k < 200 ? 1.0 : 1.3) - f);
      core::FeedControlInput in{f, 750.0, ov, 0.008, true};
      ov = ctl.step(in).override_pct;
    }
    return ctl.model();
  }

  static std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void write(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << text;
  }
  void expect_load_error(const std::string& text, const std::string& what) {
    const fs::path p = dir_ / "bad.model";
    write(p, text);
    try {
      (void)load_model(p);
      FAIL() << "loaded a bad file; expected: " << what;
    } catch (const ModelFileError& e) {
      EXPECT_THAT(e.what(), HasSubstr(p.string()));
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  }

  fs::path dir_;
};

TEST_F(ModelStore, RoundTripIsExact) {
  const core::FnnModel m = learned_model();
  const fs::path p = dir_ / "m.model";
  save_model_atomic(p, m);
  const core::FnnModel back = load_model(p);
  EXPECT_EQ(back.shape, m.shape);
  EXPECT_EQ(back.params.wa, m.params.wa);
  EXPECT_EQ(back.params.centre, m.params.centre);
  EXPECT_EQ(back.params.sigma, m.params.sigma);
  EXPECT_EQ(back.params.we, m.params.we);
  EXPECT_EQ(back.params.wf, m.params.wf);
  EXPECT_EQ(back.we_initial, m.we_initial);
  EXPECT_EQ(back.learner.phase, m.learner.phase);
  EXPECT_EQ(back.learner.cost_filtered, m.learner.cost_filtered);
  EXPECT_EQ(back.learner.updates, m.learner.updates);
  ASSERT_EQ(back.covariance.size(), 1u);
  EXPECT_EQ(back.covariance[0], m.covariance[0]);
  EXPECT_EQ(core::model_to_text(back), read(p));  // byte-identical re-save
}

TEST_F(ModelStore, Fnn5ModelRoundTripIsExactIncludingTheSmallGaussianWeights) {
  core::FnnFeedControllerConfig c;
  c.membership = core::MembershipKind::kFnn5;
  core::FnnModel m = c.default_model();
  m.params.w23(3, 4) += 0.125;  // a weight that differs from the Gaussian fit
  const fs::path p = dir_ / "fnn5.model";
  save_model_atomic(p, m);
  const core::FnnModel back = load_model(p);
  EXPECT_EQ(core::membership_list(back.shape), "fnn5,fnn5");
  EXPECT_EQ(back.shape, m.shape);
  EXPECT_EQ(back.params.w23, m.params.w23);
  EXPECT_THAT(read(p), HasSubstr("\nw23 13 "));
}

// Mixed model (Gaussian e, FNN5 ec): the shape line carries one kind per
// input and w23 has rows for ec's seven terms only.
TEST_F(ModelStore, MixedModelRoundTripIsExactWithOneKindPerInput) {
  core::FnnFeedControllerConfig c;
  c.membership = core::InputMemberships::per_input({core::MembershipKind::kGaussian, core::MembershipKind::kFnn5});
  core::FnnModel m = c.default_model();
  ASSERT_EQ(m.params.w23.rows(), 7);
  m.params.w23(6, 2) -= 0.25;
  const fs::path p = dir_ / "mixed.model";
  save_model_atomic(p, m);
  const std::string text = read(p);
  EXPECT_THAT(text, HasSubstr("cncfnn-model 2\nshape 2 7 1 min gaussian,fnn5\n"));
  EXPECT_THAT(text, HasSubstr("\nw23 6 "));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("\nw23 7 ")));
  const core::FnnModel back = load_model(p);
  EXPECT_EQ(back.shape, m.shape);
  EXPECT_EQ(core::membership_list(back.shape), "gaussian,fnn5");
  EXPECT_EQ(back.params.w23, m.params.w23);
  EXPECT_EQ(core::model_to_text(back), text);  // byte-identical re-save
  EXPECT_THAT(text, ::testing::Not(HasSubstr("fnn5_anchor")));  // a default model: not located yet
  // A learned controller's model carries the anchors of ec's seven terms.
  const core::FnnModel learned = learned_model(c);
  ASSERT_TRUE(learned.params.fnn5_anchor.allFinite());
  save_model_atomic(p, learned);
  const std::string learned_text = read(p);
  EXPECT_THAT(learned_text, HasSubstr("\nw23 6 "));
  EXPECT_THAT(learned_text, HasSubstr("\nfnn5_anchor 0 "));
  EXPECT_THAT(learned_text, HasSubstr("\nfnn5_anchor 6 "));
  EXPECT_THAT(learned_text, ::testing::Not(HasSubstr("\nfnn5_anchor 7 ")));
  const core::FnnModel learned_back = load_model(p);
  EXPECT_EQ(learned_back.params.fnn5_anchor, learned.params.fnn5_anchor);
  EXPECT_EQ(learned_back.params.w23, learned.params.w23);
  EXPECT_EQ(learned_back.learner.fnn5_next_term, learned.learner.fnn5_next_term);
  EXPECT_EQ(core::model_to_text(learned_back), learned_text);
}

/// `text` without its lines that start with `key` and with its checksum
/// recomputed: a file as a writer without those lines would have made it.
std::string without_lines(const std::string& text, const std::string& key) {
  std::string out;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t end = text.find('\n', pos) + 1;
    const std::string line = text.substr(pos, end - pos);
    if (line.rfind(key, 0) != 0 && line.rfind("crc32 ", 0) != 0) out += line;
    pos = end;
  }
  std::array<char, 16> hex{};
  std::snprintf(hex.data(), hex.size(), "%08x", core::crc32(out));
  return out + "crc32 " + hex.data() + "\n";
}

// A version 2 file of the writer before the anchors (no fnn5_anchor lines, a
// learner line of three values) loads; the controller then locates the
// anchors as it did for every file before, and the re-save carries them.
TEST_F(ModelStore, Version2FilesWithoutAnchorLinesLoadAndTheAnchorsAreLocated) {
  core::FnnFeedControllerConfig c;
  c.membership = core::MembershipKind::kFnn5;
  const core::FnnModel learned = learned_model(c);
  std::string text = without_lines(core::model_to_text(learned), "fnn5_anchor ");
  const std::string learner = "\nlearner ";
  const std::size_t at = text.find(learner);
  const std::size_t end = text.find('\n', at + 1);
  text.erase(text.rfind(' ', end), end - text.rfind(' ', end));  // drop fnn5_next_term
  text = without_lines(text, "fnn5_anchor ");                       // checksum again
  ASSERT_THAT(text, ::testing::Not(HasSubstr("fnn5_anchor")));
  const fs::path p = dir_ / "v2-old.model";
  write(p, text);
  const core::FnnModel back = load_model(p);
  EXPECT_EQ(back.params.w23, learned.params.w23);
  EXPECT_TRUE(back.params.fnn5_anchor.array().isNaN().all()) << "not located: NaN";
  EXPECT_EQ(back.learner.fnn5_next_term, 0);
  EXPECT_EQ(back.learner.updates, learned.learner.updates);
  core::FnnFeedController ctl(c);
  ctl.load_model(back);
  const Eigen::MatrixXd& located = ctl.network().params().fnn5_anchor;
  ASSERT_TRUE(located.allFinite());
  core::FnnNetwork refreshed = ctl.network();
  refreshed.refresh_fnn5_extrema();
  EXPECT_EQ(located, refreshed.params().fnn5_anchor);  // every term located at load
  EXPECT_THAT(core::model_to_text(ctl.model()), HasSubstr("\nfnn5_anchor 13 "));
}

TEST_F(ModelStore, BadAnchorLinesAreRejectedWithTheirLineValueAndAllowedRange) {
  core::FnnFeedControllerConfig c;
  c.membership = core::InputMemberships::per_input({core::MembershipKind::kGaussian, core::MembershipKind::kFnn5});
  const std::string good = core::model_to_text(learned_model(c));
  auto line_of = [&good](const std::string& key) {
    const auto pos = good.find("\n" + key);
    return std::to_string(2 + std::count(good.begin(), good.begin() + static_cast<long>(pos), '\n'));
  };
  auto with_line = [&good](const std::string& key, const std::string& replacement) {
    std::string t = good;
    const auto start = t.find("\n" + key) + 1;
    t.replace(start, t.find('\n', start) - start, replacement);
    return t;
  };
  const std::string l0 = line_of("fnn5_anchor 0 "), l3 = line_of("fnn5_anchor 3 ");
  expect_load_error(with_line("fnn5_anchor 0 ", "fnn5_anchor 0 nan 0.5"),
                    ":" + l0 + ": fnn5_anchor 0 x_lo = nan: must be finite and in [-2, 2]");
  expect_load_error(with_line("fnn5_anchor 3 ", "fnn5_anchor 3 -0.5 2.5"),
                    ":" + l3 + ": fnn5_anchor 3 x_hi = 2.5: must be finite and in [-2, 2]");
  expect_load_error(with_line("fnn5_anchor 3 ", "fnn5_anchor 3 -0.5 inf"), ":" + l3 + ": fnn5_anchor 3 x_hi = inf");
  expect_load_error(with_line("fnn5_anchor 3 ", "fnn5_anchor 3 x 0.5"), ":" + l3 + ": 'x' is not a number");
  expect_load_error(with_line("fnn5_anchor 3 ", "fnn5_anchor 3 0.5"), ":" + l3 + ": 'fnn5_anchor' has 2 values, expected 3");
  expect_load_error(with_line("fnn5_anchor 3 ", "fnn5_anchor 4 0.5 0.5"),
                    ":" + l3 + ": fnn5_anchor value 4 must be in [3, 3]");
  // All rows or none: a missing last row.
  expect_load_error(with_line("fnn5_anchor 6 ", "wf 3"), ":" + line_of("fnn5_anchor 6 ") +
                                                            ": expected 'fnn5_anchor', found 'wf'");
  // The round robin's term must be one of the model's FNN5 terms.
  const std::string learner = line_of("learner ");
  std::string bad_term = good;
  {
    const auto start = bad_term.find("\nlearner ") + 1;
    const auto end = bad_term.find('\n', start);
    bad_term.replace(bad_term.rfind(' ', end) + 1, end - bad_term.rfind(' ', end) - 1, "7");
  }
  expect_load_error(bad_term, ":" + learner + ": learner value 7 must be in [0, 6]");
  // No anchors in a model without FNN5 inputs.
  const std::string gaussian = core::model_to_text(learned_model());
  std::string stray = gaussian;
  const auto wf = stray.find("\nwf ") + 1;
  stray.insert(wf, "fnn5_anchor 0 0 1\n");
  const std::string wf_line = std::to_string(1 + std::count(stray.begin(), stray.begin() + static_cast<long>(wf), '\n'));
  expect_load_error(stray, ":" + wf_line + ": 'fnn5_anchor' in a model without FNN5 inputs");
}

// A version 1 file as the version 1 writer made it: one membership word for
// every input, checksum over that text.
std::string as_version_1(const core::FnnModel& m) {
  std::string text = core::model_to_text(m);
  text.replace(0, text.find('\n'), "cncfnn-model 1");
  const std::string list = core::membership_list(m.shape);  // "fnn5,fnn5"
  text.replace(text.find(list), list.size(), std::string(core::to_string(m.shape.membership[0])));
  text.erase(text.rfind("crc32 "));
  std::array<char, 16> hex{};
  std::snprintf(hex.data(), hex.size(), "%08x", core::crc32(text));
  return text + "crc32 " + hex.data() + "\n";
}

TEST_F(ModelStore, Version1FilesStillLoadWithTheirOneKindForEveryInput) {
  for (const auto kind : {core::MembershipKind::kGaussian, core::MembershipKind::kFnn5}) {
    core::FnnFeedControllerConfig c;
    c.membership = kind;
    core::FnnModel m = c.default_model();
    if (kind == core::MembershipKind::kFnn5) m.params.w23(13, 4) += 0.125;
    const std::string v1 = as_version_1(m);
    ASSERT_THAT(v1, HasSubstr("cncfnn-model 1\nshape 2 7 1 min " + std::string(core::to_string(kind)) + "\nwa "));
    const fs::path p = dir_ / "v1.model";
    write(p, v1);
    const core::FnnModel back = load_model(p);
    EXPECT_EQ(back.shape, m.shape) << core::membership_list(back.shape);
    EXPECT_EQ(back.params.w23, m.params.w23);  // v1's rows i T + j are v2's rows when every input is FNN5
    EXPECT_EQ(back.params.we, m.params.we);
    EXPECT_TRUE(back.params.fnn5_anchor.array().isNaN().all()) << "v1 has no anchors: located at load";
    EXPECT_THAT(core::model_to_text(back), HasSubstr("cncfnn-model 2\n"));  // re-saved as version 2
    if (kind == core::MembershipKind::kFnn5) {
      core::FnnFeedController ctl(c);
      ctl.load_model(back);
      EXPECT_TRUE(ctl.network().params().fnn5_anchor.allFinite()) << "anchors located at load";
      EXPECT_EQ(ctl.network().params().w23, m.params.w23);
    }
  }
}

TEST_F(ModelStore, BadMembershipInTheShapeLineNamesLineValueAndAllowedSet) {
  const std::string good = core::model_to_text(core::FnnFeedControllerConfig{}.default_model());
  auto shape_with = [&good](const std::string& list) {
    std::string t = good;
    t.replace(t.find("gaussian,gaussian"), 17, list);
    return t;
  };
  expect_load_error(shape_with("gaussian,triangle"),
                    ":2: unknown membership 'triangle' in 'gaussian,triangle' (allowed: gaussian, fnn5)");
  expect_load_error(shape_with("gaussian"),
                    ":2: membership 'gaussian' has 1 kinds for 2 inputs (one per input, comma separated, each of: "
                    "gaussian, fnn5)");
  expect_load_error(shape_with("fnn5,gaussian,fnn5"), ":2: membership 'fnn5,gaussian,fnn5' has 3 kinds for 2 inputs");
  expect_load_error(shape_with("gaussian,"), ":2: unknown membership '' in 'gaussian,'");
  std::string v1 = shape_with("gaussian,fnn5");
  v1.replace(0, v1.find('\n'), "cncfnn-model 1");
  expect_load_error(v1, ":2: unknown membership 'gaussian,fnn5' (allowed: gaussian, fnn5)");  // v1: one word
}

TEST_F(ModelStore, MissingFileNamesTheFile) {
  EXPECT_THROW(
      {
        try {
          (void)load_model(dir_ / "nope.model");
        } catch (const ModelFileError& e) {
          EXPECT_THAT(e.what(), HasSubstr("nope.model"));
          EXPECT_THAT(e.what(), HasSubstr("cannot open"));
          throw;
        }
      },
      ModelFileError);
}

TEST_F(ModelStore, ADirectoryIsNamedAsOne) {
  try {
    (void)load_model(dir_);
    FAIL() << "loaded a directory";
  } catch (const ModelFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir_.string() + ": is a directory, not a model file"));
  }
}

TEST_F(ModelStore, TruncatedFileIsRejected) {
  const std::string text = core::model_to_text(learned_model());
  expect_load_error(text.substr(0, text.size() / 2), "truncated");
  expect_load_error("", "empty");
}

TEST_F(ModelStore, CorruptedByteIsCaughtByTheChecksum) {
  std::string text = core::model_to_text(learned_model());
  const auto pos = text.find("we 0 ") + 7;
  text[pos] = text[pos] == '1' ? '2' : '1';
  expect_load_error(text, "checksum mismatch");
}

TEST_F(ModelStore, WrongVersionIsRejected) {
  std::string text = core::model_to_text(learned_model());
  text.replace(0, text.find('\n'), "cncfnn-model 7");
  expect_load_error(text, "format version 7 is not supported");
}

TEST_F(ModelStore, WrongSizeIsRejected) {
  std::string text = core::model_to_text(learned_model());
  const auto start = text.find("wa ");
  const auto end = text.find('\n', start);
  text.replace(start, end - start, "wa 0.02");
  expect_load_error(text, "'wa' has 1 values, expected 2");
  std::string shape = core::model_to_text(learned_model());
  shape.replace(shape.find("shape 2 7 1"), 11, "shape 2 9 1");
  expect_load_error(shape, "'centre' has 7 values, expected 9");
}

TEST_F(ModelStore, NotANumberIsRejectedWithItsLine) {
  std::string text = core::model_to_text(learned_model());
  const auto at = text.find("centre 0 ") + 9;
  text.insert(at, "x");
  expect_load_error(text, ":4: 'x");
}

TEST_F(ModelStore, FailedSaveLeavesThePreviousFileIntact) {
  const fs::path p = dir_ / "m.model";
  const core::FnnModel good = learned_model();
  save_model_atomic(p, good);
  const std::string before = read(p);
  core::FnnModel bad = good;
  bad.params.sigma(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(save_model_atomic(p, bad), ModelFileError);
  EXPECT_EQ(read(p), before);
  EXPECT_THROW(save_model_atomic(dir_ / "no-such-dir" / "m.model", good), ModelFileError);
  EXPECT_EQ(read(p), before);
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename(), "m.model") << "temporary file left behind";
  }
}

TEST_F(ModelStore, KillDuringRepeatedSavesLeavesALoadableModel) {
  const fs::path p = dir_ / "m.model";
  const core::FnnModel m = learned_model();
  save_model_atomic(p, m);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    for (;;) save_model_atomic(p, m);  // killed below, mid-write at some point
  }
  ::usleep(200000);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  const core::FnnModel back = load_model(p);
  EXPECT_EQ(back.params.we, m.params.we);
}

pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

// kill -9 mid-save leaves model.txt.tmp.<pid>; nothing else would remove it,
// and enough of them fill a small state directory (every save then fails).
TEST_F(ModelStore, StaleTempFilesOfGoneProcessesAreRemovedAndNothingElse) {
  const fs::path p = dir_ / "model.txt";
  save_model_atomic(p, learned_model());
  const std::string model_text = read(p);
  const pid_t live = ::fork();
  ASSERT_GE(live, 0);
  if (live == 0) {
    ::pause();
    ::_exit(0);
  }
  const std::string dead = std::to_string(dead_pid());
  const std::vector<std::string> stale = {"model.txt.tmp." + dead, "model.txt.tmp." + std::to_string(::getpid())};
  const std::vector<std::string> kept = {"model.txt.tmp." + std::to_string(live),  // a save in progress
                                         "other.txt.tmp." + dead,                   // another model's
                                         "model.txt.tmp.", "model.txt.tmp.12x", "model.txt.tmp.-5",
                                         "model.txt.bad-1700000000", "model.txt.tmpfoo"};
  for (const auto& n : stale) write(dir_ / n, "half a model");
  for (const auto& n : kept) write(dir_ / n, "keep");
  const std::vector<fs::path> removed = remove_stale_temp_files(p);
  ::kill(live, SIGKILL);
  ::waitpid(live, nullptr, 0);
  EXPECT_EQ(removed.size(), stale.size());
  for (const auto& n : stale) {
    EXPECT_FALSE(fs::exists(dir_ / n)) << n;
    EXPECT_NE(std::find(removed.begin(), removed.end(), dir_ / n), removed.end()) << n;
  }
  for (const auto& n : kept) EXPECT_EQ(read(dir_ / n), "keep") << n;
  EXPECT_EQ(read(p), model_text);
  EXPECT_TRUE(remove_stale_temp_files(dir_ / "no-such-dir" / "model.txt").empty());
}

}  // namespace
}  // namespace cncfnn::config
