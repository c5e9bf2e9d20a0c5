// roboclean nir emulate / scan, as a user runs them.
#include <gtest/gtest.h>

#include <cmath>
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
                       " --raw --json; rc=$?; kill $pid; exit $rc");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto doc = nlohmann::json::parse(r.output);
  EXPECT_EQ(doc["calibrated"], false);
  EXPECT_EQ(doc["raw"].size(), 201u);
  EXPECT_EQ(doc["dark"].size(), 201u);
  EXPECT_EQ(doc["wavelengths_nm"][0], 1550.0);
  EXPECT_GT(doc["raw"][0].get<double>(), doc["dark"][0].get<double>() + 0.1);
  EXPECT_EQ(doc["sensor"]["serial"], "EMU-0001");
}

// Starts `nir emulate --listen SOCK ARGS`, runs `then` once the socket exists, stops it.
std::string with_emulator(const std::string& sock, const std::string& args,
                          const std::string& then) {
  std::string bin = roboclean_binary();
  return "rm -f " + sock + "; " + bin + " nir emulate --listen " + sock + " " + args +
         " </dev/null >/dev/null & pid=$!; for i in $(seq 100); do [ -S " + sock +
         " ] && break; sleep 0.02; done; " + then + " 2>&1; rc=$?; kill $pid; wait $pid; exit $rc";
}

TEST(CliNir, CalibratedScanWithASavedWhiteReferenceClassifiesPeanut) {
  auto dir = std::filesystem::temp_directory_path();
  auto sock = (dir / "cli_nir_cal.sock").string();
  auto white = (dir / "cli_nir_white.json").string();
  std::string bin = roboclean_binary();
  // The tile under the sensor: save a raw scan of it.
  auto r = run_command(with_emulator(sock, "--material white_reference --noise 0",
                                     bin + " nir scan --raw --json --tty " + sock + " >" + white));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Then the powder (the synthetic config/nir library), calibrated against that tile.
  r = run_command(with_emulator(
      sock,
      "--library " + source_path("config/nir") + " --material peanut_flour --seed 3 --noise 0.0005",
      bin + " nir scan --json --tty " + sock + " --white " + white + " --model " +
          source_path("config/nir/allergen-model.json")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto doc = nlohmann::json::parse(r.output);
  EXPECT_EQ(doc["calibrated"], true);
  ASSERT_EQ(doc["absorbance"].size(), 201u);
  ASSERT_EQ(doc["reflectance"].size(), 201u);
  EXPECT_EQ(doc["quality"], "ok");
  EXPECT_EQ(doc["classification"]["label"], "peanut_flour") << doc["classification"].dump();
  // A = log10(1/R) point by point; peanut reflects less than the tile.
  double r0 = doc["reflectance"][100].get<double>();
  EXPECT_NEAR(doc["absorbance"][100].get<double>(), std::log10(1.0 / r0), 1e-9);
  EXPECT_LT(r0, 0.9);

  // A white file from another grid is refused, naming the file.
  r = run_command(with_emulator(
      sock, "--material dust", bin + " nir scan --tty " + sock + " --points 101 --white " + white));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(white + ": its wavelength grid (201 points)"), std::string::npos)
      << r.output;
  std::filesystem::remove(white);
}

TEST(CliNir, PromptedWhiteReferenceOfTheTileItselfIsFlat) {
  auto sock = (std::filesystem::temp_directory_path() / "cli_nir_prompt.sock").string();
  auto r = run_command(with_emulator(sock, "--material white_reference --noise 0",
                                     "{ printf '\\n\\n' | " + roboclean_binary() +
                                         " nir scan --json --white prompt --tty " + sock +
                                         " 2>/dev/null; }"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto doc = nlohmann::json::parse(r.output);
  ASSERT_EQ(doc["reflectance"].size(), 201u);
  for (size_t i = 0; i < 201; i += 20) {
    EXPECT_NEAR(doc["reflectance"][i].get<double>(), 1.0, 1e-5) << i;
    EXPECT_NEAR(doc["absorbance"][i].get<double>(), 0.0, 1e-5) << i;
  }
  EXPECT_FALSE(doc.contains("classification"));
}

TEST(CliNir, ErrorsAreClear) {
  auto scan = run_command(roboclean_binary() + " nir scan --tty /dev/null");
  EXPECT_EQ(scan.exit_code, 2);
  EXPECT_NE(scan.output.find("--white FILE"), std::string::npos) << scan.output;
  auto r = run_command(roboclean_binary() + " nir scan --raw --tty /nonexistent/ttyACM9");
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
