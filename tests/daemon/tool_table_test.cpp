// The tool table: read with messages naming file, line, key and value;
// written atomically and read back equal.
#include "daemon/tool_table.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "config/config_error.hpp"

namespace cncfnn::daemon {
namespace {

namespace fs = std::filesystem;

// The config's: references in (150, 1500) N, FMIN..FMAX 40..150 %.
const ToolLimits kLimits{{150.0, 1500.0}, 40.0, 150.0};

class ToolTableTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cncfnn-tools-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& text) const {
    std::ofstream(dir_ / "tools.yaml") << text;
    return dir_ / "tools.yaml";
  }
  std::string error_of(const std::string& text) const {
    try {
      (void)ToolTable::load(write(text), kLimits);
    } catch (const config::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(ToolTableTest, NoFileIsAnEmptyTableAndAGoodFileIsRead) {
  EXPECT_EQ(ToolTable::load(dir_ / "none.yaml", kLimits).size(), 0u);
  const ToolTable t = ToolTable::load(write("tools:\n  - {number: 1, reference_n: 700}\n  - {number: 7, reference_n: 420.5}\n"), kLimits);
  EXPECT_EQ(t.size(), 2u);
  ASSERT_TRUE(t.find(7).has_value());
  EXPECT_EQ(t.find(7)->reference_n, 420.5);
  EXPECT_FALSE(t.find(2).has_value());
}

TEST_F(ToolTableTest, BadEntriesAreNamedWithLineKeyAndValue) {
  EXPECT_NE(error_of("tools:\n  - {number: 1, reference_n: lots}\n").find("tools.yaml:2:"), std::string::npos);
  EXPECT_NE(error_of("tools:\n  - {number: 1, reference_n: lots}\n").find("reference_n = lots: must be a number"),
            std::string::npos)
      << error_of("tools:\n  - {number: 1, reference_n: lots}\n");
  EXPECT_NE(error_of("tools:\n  - {number: 0, reference_n: 500}\n").find("number = 0: must be in [1, 99999999]"),
            std::string::npos)
      << error_of("tools:\n  - {number: 0, reference_n: 500}\n");
  EXPECT_NE(error_of("tools:\n  - {number: 3, reference_n: 500}\n  - {number: 3, reference_n: 600}\n")
                .find("a second entry for this tool"),
            std::string::npos);
  EXPECT_NE(error_of("tools:\n  - {number: 3, refrence_n: 500}\n").find("unknown key"), std::string::npos);
}

TEST_F(ToolTableTest, EveryKeyButTheNumberIsOptionalAndAMissingOneIsTheConfigs) {
  const ToolTable t = ToolTable::load(
      write("tools:\n  - {number: 7, reference_n: 420, override_min_pct: 50, override_max_pct: 120, teeth: 3, "
            "model: model-t7.txt}\n  - {number: 8, teeth: 4}\n"),
      kLimits);
  const ResolvedTool config{{750.0, 40.0, 150.0, 2}, "model.txt"};
  const ResolvedTool t7 = resolve_tool(t.find(7), config);
  EXPECT_EQ(t7.settings.reference_n, 420.0);
  EXPECT_EQ(t7.settings.override_min_pct, 50.0);
  EXPECT_EQ(t7.settings.override_max_pct, 120.0);
  EXPECT_EQ(t7.settings.teeth, 3);
  EXPECT_EQ(t7.model, "model-t7.txt");
  const ResolvedTool t8 = resolve_tool(t.find(8), config);
  EXPECT_EQ(t8.settings.reference_n, 750.0);
  EXPECT_EQ(t8.settings.override_max_pct, 150.0);
  EXPECT_EQ(t8.settings.teeth, 4);
  EXPECT_EQ(t8.model, "model.txt");
  const ResolvedTool t9 = resolve_tool(t.find(9), config);  // not in the table
  EXPECT_EQ(t9.settings.reference_n, 750.0);
  EXPECT_EQ(t9.settings.teeth, 2);
  EXPECT_EQ(t9.model, "model.txt");
}

TEST_F(ToolTableTest, LimitsOutsideTheConfigsAndBadTeethOrModelNamesAreNamedWithTheAllowedRange) {
  const auto has = [&](const std::string& text, const std::string& what) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  has("tools:\n  - {number: 1, override_max_pct: 200}\n", "override_max_pct = 200: must be in [40, 150]");
  has("tools:\n  - {number: 1, override_min_pct: 20}\n", "override_min_pct = 20: must be in [40, 150]");
  has("tools:\n  - {number: 1, override_min_pct: 120, override_max_pct: 100}\n",
      "FMIN 120 % must not exceed FMAX 100 %");
  has("tools:\n  - {number: 1, override_min_pct: 160}\n", "override_min_pct = 160: must be in [40, 150]");
  has("tools:\n  - {number: 1, reference_n: 1500}\n", "reference_n = 1500: must be in (150, 1500)");
  has("tools:\n  - {number: 1, teeth: 0}\n", "teeth = 0: must be in [1, 64]");
  has("tools:\n  - {number: 1, model: ../etc/passwd}\n", "must be a file name in the state directory");
  has("tools:\n  - {number: 1, model: tools.yaml}\n", "must be a file name in the state directory");
  has("tools:\n  - {number: 1, teeth: 0}\n", "tools.yaml:2:");
}

TEST_F(ToolTableTest, SavedTableReadsBackEqualAndAnEmptyOneToo) {
  ToolTable t;
  const fs::path f = dir_ / "tools.yaml";
  t.save(f);
  EXPECT_EQ(ToolTable::load(f, kLimits).size(), 0u);
  t.set_reference(12, 612.25);
  t.set_reference(3, 200.1 + 0.2);  // shortest text that reads back exactly
  t.save(f);
  const ToolTable back = ToolTable::load(f, kLimits);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back.find(12)->reference_n, 612.25);
  EXPECT_EQ(back.find(3)->reference_n, 200.1 + 0.2);
  // Every key written back as read.
  write("tools:\n  - {number: 7, reference_n: 420, override_min_pct: 50, override_max_pct: 120, teeth: 3, "
        "model: model-t7.txt}\n");
  const ToolTable full = ToolTable::load(f, kLimits);
  full.save(f);
  const std::optional<ToolEntry> e = ToolTable::load(f, kLimits).find(7);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->override_min_pct, 50.0);
  EXPECT_EQ(e->override_max_pct, 120.0);
  EXPECT_EQ(e->teeth, 3);
  EXPECT_EQ(e->model, "model-t7.txt");
  EXPECT_EQ(e->reference_n, 420.0);
}

}  // namespace
}  // namespace cncfnn::daemon
