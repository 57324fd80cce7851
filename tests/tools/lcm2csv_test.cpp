// cncfnn-lcm2csv turns a daemon LCM log into a trace that plot-trace.sh reads,
// with every field decoded (the doubles too: see daemon/CMakeLists.txt).
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cncfnn_lcm/status_t.hpp"
#include "sim/run_report.hpp"

namespace {

namespace fs = std::filesystem;

TEST(Lcm2Csv, WritesOneTraceRowPerStatusRecordWithEveryFieldDecoded) {
  const fs::path dir = fs::temp_directory_path() / ("lcm2csv-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path log_path = dir / "run.lcmlog", csv_path = dir / "run.csv";
  {
    lcm::LogFile log(log_path.string(), "w");
    ASSERT_TRUE(log.good());
    for (int k = 0; k < 3; ++k) {
      cncfnn_lcm::status_t s{};
      s.t_ns = 1'000'000'000 + k * 1'000'000;
      s.force_raw_n = 801.25 + k;
      s.force_n = 749.5;
      s.reference_n = 750.0;
      s.override_cmd_pct = 97;
      s.override_applied_pct = 98;
      s.feed_mm_per_min = 135.75;
      s.phase = 2;
      s.cost = 0.0125;
      s.mode = 3;
      s.sensor_faults = 4;
      std::vector<std::uint8_t> buf(static_cast<std::size_t>(s.getEncodedSize()));
      ASSERT_GT(s.encode(buf.data(), 0, static_cast<int>(buf.size())), 0);
      lcm::LogEvent ev{};
      ev.eventnum = k;
      ev.timestamp = s.t_ns / 1000;
      ev.channel = "CNCFNN_STATUS";
      ev.datalen = static_cast<int32_t>(buf.size());
      ev.data = buf.data();
      ASSERT_EQ(log.writeEvent(&ev), 0);
      ev.channel = "OTHER";  // ignored
      ASSERT_EQ(log.writeEvent(&ev), 0);
    }
  }
  const std::string cmd = std::string(LCM2CSV_PATH) + " " + log_path.string() + " " + csv_path.string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(csv_path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], cncfnn::sim::trace_csv_header());  // the simulator's columns: one plot script for both
  EXPECT_EQ(lines[2], "0.0010,nan,nan,nan,802.25,0,0,749.50,750.0,97,98,135.75,sn,0.0125,4,1,control");
  fs::remove_all(dir);
}

}  // namespace
