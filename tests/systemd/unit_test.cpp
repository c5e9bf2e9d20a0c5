// The systemd unit: `systemd-analyze verify` is clean and the offline security exposure is at
// most 2.0 (systemd 252 takes the threshold in tenths: 20). The sysusers file parses, and
// systemd-tmpfiles creates what the tmpfiles file names.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <regex>

#include "daemon/config/exit_codes.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using roboclean::testing::run_command;

std::string unit() {
  return std::string(ROBOCLEAN_BINARY_DIR) + "/systemd/test/robocleand.service";
}

bool have_systemd_analyze() {
  return run_command("command -v systemd-analyze").exit_code == 0;
}

TEST(SystemdUnit, VerifiesClean) {
  if (!have_systemd_analyze()) GTEST_SKIP() << "systemd-analyze is not installed (package systemd)";
  auto r = run_command("systemd-analyze verify " + unit());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "") << r.output;
}

TEST(SystemdUnit, SecurityExposureIsAtMostTwo) {
  if (!have_systemd_analyze()) GTEST_SKIP() << "systemd-analyze is not installed (package systemd)";
  auto r = run_command("systemd-analyze security --offline=true --threshold=20 " + unit());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(r.output, m, std::regex(R"(Overall exposure level for \S+: ([0-9.]+))")))
      << r.output;
  EXPECT_LE(std::stod(m[1].str()), 2.0) << r.output;
}

TEST(SystemdUnit, IsANotifyServiceThatDoesNotRestartOnABadConfig) {
  auto r = run_command("cat " + unit());
  EXPECT_THAT(r.output, ::testing::HasSubstr("Type=notify\n"));
  // robocleand's exit code for a bad configuration, so systemd does not restart it in a loop.
  // Nor on a corrupt database: that needs an operator (the message says what to do).
  EXPECT_THAT(r.output,
              ::testing::HasSubstr(
                  "RestartPreventExitStatus=" + std::to_string(roboclean::config::kExitConfig) +
                  " " + std::to_string(roboclean::config::kExitDataCorrupt) + "\n"));
  EXPECT_THAT(r.output, ::testing::HasSubstr("WatchdogSec="));
  EXPECT_THAT(r.output, ::testing::HasSubstr("ExecReload=/bin/kill -HUP $MAINPID\n"));
}

// The value of `key=` in the unit's text, or "" when the key is not there.
std::string setting(const std::string& text, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("(^|\n)" + key + "=([^\n]*)"))) return "";
  return m[2].str();
}

TEST(SystemdUnit, LimitsCoreDumpsMemoryTasksAndFiles) {
  auto text = run_command("cat " + unit()).output;
  // A core dump would hold the Neato password and the API token.
  EXPECT_EQ(setting(text, "LimitCORE"), "0");
  EXPECT_THAT(setting(text, "MemoryMax"), ::testing::MatchesRegex("[0-9]+M"));
  EXPECT_THAT(setting(text, "TasksMax"), ::testing::MatchesRegex("[0-9]+"));
  EXPECT_THAT(setting(text, "LimitNOFILE"), ::testing::MatchesRegex("[0-9]+"));
  if (setting(text, "MemoryMax").empty() || setting(text, "TasksMax").empty() ||
      setting(text, "LimitNOFILE").empty())
    return;
  // Room for what robocleand needs, tight enough to stop a leak (see the comments in the unit).
  int64_t memory_mb = std::stoll(setting(text, "MemoryMax"));
  EXPECT_GE(memory_mb, 128);
  EXPECT_LE(memory_mb, 1024);
  EXPECT_GE(std::stoll(setting(text, "TasksMax")), 64);
  EXPECT_LE(std::stoll(setting(text, "TasksMax")), 512);
  EXPECT_LE(std::stoll(setting(text, "LimitNOFILE")), 1024);  // below FD_SETSIZE
  if (!have_systemd_analyze()) return;
  // systemd reads them as we mean them (a typo would be a warning and no limit).
  auto shown = run_command("systemd-analyze verify " + unit() + " 2>&1");
  EXPECT_THAT(shown.output, ::testing::Not(::testing::HasSubstr("Unknown key")));
}

TEST(SystemdUnit, SysusersParses) {
  if (run_command("command -v systemd-sysusers").exit_code != 0)
    GTEST_SKIP() << "no systemd-sysusers";
  std::string src = ROBOCLEAN_SOURCE_DIR;
  auto users = run_command("systemd-sysusers --dry-run --root=/nonexistent " + src +
                           "/systemd/roboclean.sysusers");
  EXPECT_EQ(users.exit_code, 0) << users.output;
  EXPECT_THAT(users.output, ::testing::HasSubstr("roboclean"));
}

// systemd-tmpfiles really creates what the package needs, under a scratch root.
TEST(SystemdUnit, TmpfilesCreatesTheDropInDirectory) {
  if (run_command("command -v systemd-tmpfiles").exit_code != 0)
    GTEST_SKIP() << "no systemd-tmpfiles";
  if (::geteuid() != 0) GTEST_SKIP() << "creating root-owned directories needs root";
  roboclean::testing::TempDir root;
  auto tmp = run_command("systemd-tmpfiles --create --root=" + root.path() + " " +
                         ROBOCLEAN_SOURCE_DIR + "/systemd/roboclean.tmpfiles 2>&1");
  ASSERT_EQ(tmp.exit_code, 0) << tmp.output;
  struct stat st {};
  ASSERT_EQ(::stat((root / "etc/roboclean/conf.d").c_str(), &st), 0) << tmp.output;
  EXPECT_TRUE(S_ISDIR(st.st_mode));
  EXPECT_EQ(st.st_mode & 07777, 0755u);
  EXPECT_EQ(st.st_uid, 0u);
}

}  // namespace
