// roboclean nir emulate / scan, as a user runs them.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"

namespace roboclean::testing {
namespace {

TEST(CliNir, ScanAgainstTheEmulatorOnASocket) {
  auto sock = (std::filesystem::temp_directory_path() / "cli_nir_emu.sock").string();
  std::string bin = roboclean_binary();
  auto r = run_command("rm -f " + sock + "; " + bin + " nir emulate --listen " + sock +
                       " --material wheat_flour --noise 0 </dev/null >/dev/null & pid=$!; "
                       "for i in $(seq 100); do [ -S " +
                       sock + " ] && break; sleep 0.02; done; " + bin + " nir scan --tty " + sock +
                       " --json; rc=$?; kill $pid; exit $rc");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto doc = nlohmann::json::parse(r.output);
  EXPECT_EQ(doc["calibrated"], false);
  EXPECT_EQ(doc["raw"].size(), 201u);
  EXPECT_EQ(doc["dark"].size(), 201u);
  EXPECT_EQ(doc["wavelengths_nm"][0], 1550.0);
  EXPECT_GT(doc["raw"][0].get<double>(), doc["dark"][0].get<double>() + 0.1);
  EXPECT_EQ(doc["sensor"]["serial"], "EMU-0001");
}

TEST(CliNir, ErrorsAreClear) {
  auto r = run_command(roboclean_binary() + " nir scan --tty /nonexistent/ttyACM9");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("/nonexistent/ttyACM9"), std::string::npos) << r.output;
  r = run_command(roboclean_binary() + " nir emulate --material gravel </dev/null");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("'gravel' is not in the library"), std::string::npos) << r.output;
  r = run_command(roboclean_binary() + " nir emulate --pty --listen /tmp/x");
  EXPECT_EQ(r.exit_code, 2);
  r = run_command(roboclean_binary() + " nir frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown nir command"), std::string::npos);
}

}  // namespace
}  // namespace roboclean::testing
