// Warm start: a persisted model is taken only if valid and of this
// controller's shape; anything else is kept aside under a name no other file
// has, so learned data is never lost; temp files of killed saves are removed.
#include "daemon/model_persistence.hpp"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "config/model_store.hpp"
#include "core/fnn_feed_controller.hpp"
#include "core/fnn_model_text.hpp"

namespace cncfnn::daemon {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary | std::ios::trunc) << text; }

/// Every file in `dir` whose name starts with `prefix`.
std::vector<fs::path> files_starting(const fs::path& dir, const std::string& prefix) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind(prefix, 0) == 0) out.push_back(e.path());
  }
  return out;
}

class WarmStart : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cncfnn-warm-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path model_path() const { return dir_ / "model.txt"; }
  const core::FnnShape shape_ = core::FnnFeedControllerConfig{}.default_model().shape;  // 2 x 7 x 1
  fs::path dir_;
};

TEST_F(WarmStart, AValidModelOfThisShapeIsTaken) {
  config::save_model_atomic(model_path(), core::FnnFeedControllerConfig{}.default_model());
  const WarmStartResult r = load_warm_start(model_path(), shape_);
  ASSERT_TRUE(r.model.has_value()) << r.message;
  EXPECT_FALSE(r.rejected);
  EXPECT_TRUE(fs::exists(model_path()));
  EXPECT_TRUE(files_starting(dir_, "model.txt.bad-").empty());
}

// CRC-valid, learned, but 5 terms: it used to be loaded, found not to fit the
// controller and then overwritten by the next save.
TEST_F(WarmStart, AValidModelOfAnotherShapeIsKeptAsideUnchanged) {
  core::FnnShape five = shape_;
  five.terms = 5;
  config::save_model_atomic(model_path(), core::make_default_model(five, {0.02, 0.0003}, {0.5}));
  const std::string original = read(model_path());
  const WarmStartResult r = load_warm_start(model_path(), shape_);
  EXPECT_FALSE(r.model.has_value());
  EXPECT_TRUE(r.rejected);
  ASSERT_TRUE(r.bad_file_kept_aside) << r.message;
  EXPECT_THAT(r.message, HasSubstr("shape (2 inputs, 5 terms, 1 output, t-norm min, membership gaussian,gaussian) "
                                   "does not fit this controller (2 inputs, 7 terms"));
  EXPECT_THAT(r.message, HasSubstr("kept aside as " + r.kept_aside_as.string()));
  EXPECT_FALSE(fs::exists(model_path()));  // the next save cannot overwrite it
  EXPECT_EQ(read(r.kept_aside_as), original);
}

// Two rejected files within one second were both renamed to
// model.txt.bad-<second>: the second rename replaced the first.
TEST_F(WarmStart, KeepingAsideNeverReplacesAFileKeptAsideBefore) {
  const auto now = std::chrono::duration_cast<std::chrono::seconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count();
  std::vector<fs::path> earlier;
  for (long long t = now - 1; t <= now + 2; ++t) {  // whatever second the calls below fall in
    earlier.push_back(dir_ / ("model.txt.bad-" + std::to_string(t)));
    earlier.push_back(dir_ / ("model.txt.bad-" + std::to_string(t) + "-2"));
  }
  for (const auto& p : earlier) write(p, "kept before: " + p.filename().string());
  std::vector<fs::path> aside;
  for (const char* garbage : {"garbage one\n", "garbage two\n", "garbage three\n"}) {
    write(model_path(), garbage);
    const WarmStartResult r = load_warm_start(model_path(), shape_);
    ASSERT_TRUE(r.bad_file_kept_aside) << r.message;
    EXPECT_EQ(read(r.kept_aside_as), garbage);
    aside.push_back(r.kept_aside_as);
  }
  for (const auto& p : earlier) EXPECT_EQ(read(p), "kept before: " + p.filename().string());
  EXPECT_EQ(files_starting(dir_, "model.txt.bad-").size(), earlier.size() + 3);
  EXPECT_NE(aside[0], aside[1]);
  EXPECT_NE(aside[1], aside[2]);
}

// A NaN filtered cost (CRC valid) kept the learner in EBP for ever.
TEST_F(WarmStart, ANanLearnerCostIsRejectedNamingItsLineAndKeptAside) {
  core::FnnModel m = core::FnnFeedControllerConfig{}.default_model();
  m.learner.cost_filtered = 0.25;
  std::string text = core::model_to_text(m);
  text.replace(text.find("learner ebp 0.25 "), 17, "learner ebp nan ");
  text.erase(text.rfind("crc32 "));
  std::array<char, 16> hex{};
  std::snprintf(hex.data(), hex.size(), "%08x", core::crc32(text));
  text += std::string("crc32 ") + hex.data() + "\n";
  write(model_path(), text);
  const WarmStartResult r = load_warm_start(model_path(), shape_);
  EXPECT_FALSE(r.model.has_value());
  ASSERT_TRUE(r.bad_file_kept_aside) << r.message;
  EXPECT_THAT(r.message, HasSubstr("model.txt:11: learner cost_filtered = nan: must be finite and >= 0"));
  EXPECT_EQ(read(r.kept_aside_as), text);
}

// kill -9 during a save leaves model.txt.tmp.<pid>; nothing removed them.
TEST_F(WarmStart, TempFilesOfKilledSavesAreRemoved) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // a pid that is gone
  const fs::path stale = dir_ / ("model.txt.tmp." + std::to_string(child));
  write(stale, "half a save");
  WarmStartResult r = load_warm_start(model_path(), shape_);  // no model yet: cleared all the same
  EXPECT_FALSE(fs::exists(stale));
  ASSERT_EQ(r.stale_temp_files_removed.size(), 1u);
  EXPECT_THAT(r.message, HasSubstr("removed 1 temporary file(s) of killed saves (" + stale.filename().string()));
  config::save_model_atomic(model_path(), core::FnnFeedControllerConfig{}.default_model());
  write(stale, "half a save");
  r = load_warm_start(model_path(), shape_);
  EXPECT_TRUE(r.model.has_value()) << r.message;
  EXPECT_FALSE(fs::exists(stale));
}

}  // namespace
}  // namespace cncfnn::daemon
