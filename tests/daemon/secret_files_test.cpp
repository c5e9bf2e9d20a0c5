// Secret files (Neato password, token) are refused unless private to the user robocleand runs as:
// not a regular file, readable by group or others, or owned by someone else; each refusal names
// the file and the command that fixes it, and never the secret.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "daemon/config/secrets.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean::config;
using ::testing::HasSubstr;
using ::testing::Not;

TEST(SecretFiles, LooseModesAreRefusedWithTheChmodToRun) {
  roboclean::testing::TempDir dir;
  for (int mode : {0644, 0640, 0604, 0660, 0602}) {
    std::string path = dir.write("pw", "s3cr3t-pw\n", mode);
    auto r = read_secret(SecretRef{"", path}, "");
    ASSERT_FALSE(r) << "mode " << mode;
    EXPECT_THAT(r.error().message, HasSubstr(path + ": readable by group or others"));
    EXPECT_THAT(r.error().message, HasSubstr("chmod 600 " + path));
    EXPECT_THAT(r.error().message, Not(HasSubstr("s3cr3t")));
  }
  for (int mode : {0600, 0400}) {
    std::string path = dir.write("pw", "s3cr3t-pw\n", mode);
    auto r = read_secret(SecretRef{"", path}, "");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->reveal(), "s3cr3t-pw");
  }
}

TEST(SecretFiles, AFileOfAnotherUserIsRefusedWithTheChownToRun) {
  roboclean::testing::TempDir dir;
  std::string path = dir.write("pw", "s3cr3t-pw\n", 0600);
  uid_t other = ::geteuid() == 0 ? 65534 : 0;
  if (::chown(path.c_str(), other, uid_t(-1)) != 0) {
    GTEST_SKIP() << "cannot give a file to another user without root";
  }
  auto r = read_secret(SecretRef{"", path}, "");
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message,
              HasSubstr(path + ": owned by uid " + std::to_string(other) + ", not by the user"));
  EXPECT_THAT(r.error().message, HasSubstr("chown " + std::to_string(::geteuid()) + " " + path));
  EXPECT_THAT(r.error().message, Not(HasSubstr("s3cr3t")));
}

TEST(SecretFiles, ADirectoryIsNotASecret) {
  roboclean::testing::TempDir dir;
  auto r = read_secret(SecretRef{"", dir.path()}, "");
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr(dir.path() + ": not a regular file"));
}

}  // namespace
