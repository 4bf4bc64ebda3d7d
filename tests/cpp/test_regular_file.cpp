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
#include "common/io_error.hpp"
#include "common/regular_file.hpp"
#include "controller_files/controller_file.hpp"
#include "plant/plant_params.hpp"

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
  // errno 0: refused content (ConfigError); otherwise the failed call's errno (IoError).
  struct Case {
    std::string path, needle;
    int error_number;
  };
  const std::vector<Case> cases = {{empty, "has no parameters", 0},
                                   {comments, "has no parameters", 0},
                                   {dir, "a directory", EISDIR},
                                   {"/dev/null", "not a regular file", 0},
                                   {"/dev/zero", "not a regular file", 0},
                                   {fifo, "not a regular file", 0},
                                   {dir + "/missing.toml", "cannot open", ENOENT}};
  for (const auto& [path, needle, error_number] : cases) {
    SCOPED_TRACE(path);
    std::string field, what;
    int got_errno = -1;
    try {
      LoadPlantParams(path);
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      field = e.field(), what = e.what(), got_errno = 0;
    } catch (const IoError& e) {
      field = e.field(), what = e.what(), got_errno = e.error_number();
      EXPECT_EQ(e.path(), path);
    }
    EXPECT_EQ(got_errno, error_number) << what;
    EXPECT_EQ(field, "params file");
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    if (needle == "has no parameters") continue;  // an empty controller file is a parse error
    if (error_number == 0)
      EXPECT_THROW(LoadControllerFile(path), ConfigError);
    else
      EXPECT_THROW(LoadControllerFile(path), IoError);
  }
  EXPECT_FALSE(HasTomlContent(""));
  EXPECT_FALSE(HasTomlContent("  \t\r\n# x\n"));
  EXPECT_TRUE(HasTomlContent("# x\n name = \"a\"\n"));
}

}  // namespace
}  // namespace activeseat
