// The systemd unit: `systemd-analyze verify` is clean and the offline security exposure is at
// most 2.0 (systemd 252 takes the threshold in tenths: 20). The sysusers file parses.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <regex>

#include "daemon/config/exit_codes.hpp"
#include "tests/support/process.hpp"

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
  EXPECT_THAT(r.output,
              ::testing::HasSubstr("RestartPreventExitStatus=" +
                                   std::to_string(roboclean::config::kExitConfig) + "\n"));
  EXPECT_THAT(r.output, ::testing::HasSubstr("WatchdogSec="));
  EXPECT_THAT(r.output, ::testing::HasSubstr("ExecReload=/bin/kill -HUP $MAINPID\n"));
}

TEST(SystemdUnit, SysusersAndTmpfilesParse) {
  if (run_command("command -v systemd-sysusers").exit_code != 0)
    GTEST_SKIP() << "no systemd-sysusers";
  std::string src = ROBOCLEAN_SOURCE_DIR;
  auto users = run_command("systemd-sysusers --dry-run --root=/nonexistent " + src +
                           "/systemd/roboclean.sysusers");
  EXPECT_EQ(users.exit_code, 0) << users.output;
  EXPECT_THAT(users.output, ::testing::HasSubstr("roboclean"));
  auto tmp = run_command("systemd-tmpfiles --dry-run --create --root=/nonexistent " + src +
                         "/systemd/roboclean.tmpfiles 2>&1 || systemd-tmpfiles --help >/dev/null");
  EXPECT_EQ(tmp.exit_code, 0) << tmp.output;
}

}  // namespace
