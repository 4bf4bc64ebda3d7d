// The loaders of user-named files (common/regular_file.hpp): regular files of keys only.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "common/config_error.hpp"
#include "common/regular_file.hpp"
#include "plant/plant_params.hpp"
#include "controller_files/controller_file.hpp"

namespace activeseat {
namespace {

// A params or controller file that is empty, a directory, a device or a FIFO is an error naming
// it, never the defaults (issue 18); the readers do not block on a FIFO.
TEST(RegularFile, ParamsAndControllerLoadersRefuseWhatIsNotAFileOfKeys) {
  const std::string dir = ::testing::TempDir() + "/regular_file_" + std::to_string(::getpid());
  ASSERT_EQ(::mkdir(dir.c_str(), 0700) == 0 || errno == EEXIST, true);
  const std::string empty = dir + "/empty.toml", comments = dir + "/comments.toml";
  const std::string fifo = dir + "/p.fifo";
  {
    std::FILE* f = std::fopen(empty.c_str(), "w");
    std::fclose(f);
  }
  {
    std::FILE* f = std::fopen(comments.c_str(), "w");
    std::fputs("# only a comment\n\n   # and another\n", f);
    std::fclose(f);
  }
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {empty, "has no parameters"},
      {comments, "has no parameters"},
      {dir, "a directory"},
      {"/dev/null", "not a regular file"},
      {"/dev/zero", "not a regular file"},
      {fifo, "not a regular file"},
      {dir + "/missing.toml", "cannot open"}};
  for (const auto& [path, needle] : cases) {
    SCOPED_TRACE(path);
    try {
      LoadPlantParams(path);
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.field(), "params file");
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
    if (needle == "has no parameters") continue;  // an empty controller file is a parse error
    EXPECT_THROW(LoadControllerFile(path), ConfigError);
  }
  EXPECT_FALSE(HasTomlContent(""));
  EXPECT_FALSE(HasTomlContent("  \t\r\n# x\n"));
  EXPECT_TRUE(HasTomlContent("# x\n name = \"a\"\n"));
}

}  // namespace
}  // namespace activeseat
