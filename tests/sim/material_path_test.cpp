// Where the simulation finds its materials data: beside the running executable
// in the install layout (<bindir>/../share/cncfnn), never at a path of the
// source tree compiled in, so that an installed build works without it.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "sim/material.hpp"

namespace {

namespace fs = std::filesystem;

TEST(MaterialPath, IsRelativeToTheExecutableNotTheSourceTree) {
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const fs::path expected = (exe.parent_path() / ".." / "share" / "cncfnn" / "materials.yaml").lexically_normal();
  const std::string path = cncfnn::sim::default_materials_path();
  EXPECT_EQ(path, expected.string());
  EXPECT_NE(fs::path(path).parent_path(), fs::path(CNCFNN_SOURCE_DATA_DIR)) << path << " is the source tree's";
}

TEST(MaterialPath, TheBuildTreeCopyLoads) {
  const std::vector<cncfnn::sim::MaterialCoefficients> materials =
      cncfnn::sim::load_materials(cncfnn::sim::default_materials_path());
  EXPECT_NO_THROW((void)cncfnn::sim::find_material(materials, "Ti6Al4V"));
}

}  // namespace
