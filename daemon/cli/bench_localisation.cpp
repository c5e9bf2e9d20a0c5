// roboclean bench localisation [--map FILE] [--count N] [--first SEED] [--legs L]: the Botvac
// localiser on emulated robots touring a factory map and a 200 x 200 rack hall; the error of its
// estimate at every scan, and how often it thought itself lost.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <numeric>

#include "daemon/cli/commands.hpp"
#include "daemon/scenario/localisation_run.hpp"

namespace roboclean::cli {
namespace {

constexpr const char* kUsage =
    "usage: roboclean bench localisation [--map FILE] [--count N] [--first SEED] [--legs L]\n"
    "  FILE defaults to config/factory.map (run from the source tree)";

struct Figures {
  std::vector<double> errors;
  int64_t lost = 0, driven = 0;
};

void print(const std::string& floor, Figures f) {
  std::sort(f.errors.begin(), f.errors.end());
  auto at = [&](double q) {
    return f.errors.empty() ? 0.0
                            : f.errors[std::min(f.errors.size() - 1,
                                                size_t(q * double(f.errors.size() - 1) + 0.5))];
  };
  double mean = f.errors.empty() ? 0.0
                                 : std::accumulate(f.errors.begin(), f.errors.end(), 0.0) /
                                       double(f.errors.size());
  std::cout << fmt::format("{:<22} {:>7} {:>9.1f} {:>9.1f} {:>9.1f} {:>11} {:>9.0f}\n", floor,
                           f.errors.size(), mean / 10, at(0.95) / 10, f.errors.back() / 10, f.lost,
                           double(f.driven) / 1000);
}

}  // namespace

int bench_localisation(Args& args) {
  int64_t legs = 30;
  const SeedRange range = seed_range(args, {10, 101});
  const int64_t count = range.count, first = range.first;
  if (auto v = args.value("--legs")) legs = to_integer(args, "--legs", *v).value_or(0);
  std::string map_path(args.value("--map").value_or("config/factory.map"));
  args.finish();
  if (!args.ok() || legs < 1) return usage_error(args, kUsage);
  auto factory = load_map(map_path);
  if (!factory) {
    std::cerr << "roboclean: " << factory.error().message << "\n";
    return kExitFailure;
  }
  const FactoryMap hall = scenario::rack_hall(200);
  std::cout << fmt::format("{} tours per floor (seeds {}-{}), {} legs each; errors in cm\n", count,
                           first, first + count - 1, legs);
  std::cout << fmt::format("{:<22} {:>7} {:>9} {:>9} {:>9} {:>11} {:>9}\n", "floor", "scans",
                           "mean", "p95", "max", "lost scans", "driven m");
  for (const auto& [name, map] :
       {std::pair<std::string, const FactoryMap*>{map_path, &*factory},
        std::pair<std::string, const FactoryMap*>{"rack hall 200x200", &hall}}) {
    Figures f;
    for (int64_t seed = first; seed < first + count; ++seed) {
      scenario::LocalisationOptions o;
      o.seed = uint64_t(seed);
      o.legs = int32_t(legs);
      o.robot = RobotId(1 + seed % int64_t(map->grid.bases().size()));
      auto r = scenario::run_localisation(*map, o);
      f.errors.insert(f.errors.end(), r.errors_mm.begin(), r.errors_mm.end());
      f.lost += std::count(r.lost.begin(), r.lost.end(), true);
      f.driven += r.driven_mm;
    }
    print(name, std::move(f));
  }
  return kExitOk;
}

}  // namespace roboclean::cli
