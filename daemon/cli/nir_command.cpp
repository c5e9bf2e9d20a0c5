// roboclean nir train|classify|evaluate|emulate|scan: one function per subcommand, in three
// files (nir_model_command.cpp, nir_evaluate_command.cpp, nir_sensor_command.cpp).
#include "daemon/cli/commands.hpp"

namespace roboclean::cli {

int nir_train(Args& args);
int nir_classify(Args& args);
int nir_evaluate(Args& args);
int nir_emulate(Args& args);
int nir_scan(Args& args);

namespace {

constexpr const char* kUsage =
    "usage: roboclean nir train --csv FILE -o MODEL [options]\n"
    "       roboclean nir classify --model MODEL --csv FILE [--json] [--input KIND]\n"
    "       roboclean nir evaluate --csv TRAIN (--test FILE | --cv K) [--json] [options]\n"
    "       roboclean nir emulate [--pty | --listen PATH] [--material NAME] [--library DIR]\n"
    "                             [--noise X] [--seed N]\n"
    "       roboclean nir scan --tty PATH [--json] [--points N] [--raw]\n"
    "                          [--white FILE | --white prompt] [--model FILE]";

struct Subcommand {
  std::string_view name;
  int (*run)(Args&);
};

constexpr Subcommand kSubcommands[] = {
    {"train", nir_train},     {"classify", nir_classify}, {"evaluate", nir_evaluate},
    {"emulate", nir_emulate}, {"scan", nir_scan},
};

}  // namespace

int nir_command(Args& args) {
  auto sub = args.next_positional();
  for (const Subcommand& s : kSubcommands) {
    if (sub && s.name == *sub) return s.run(args);
  }
  args.error(sub ? "unknown nir command '" + *sub + "'" : "missing nir command");
  return usage_error(args, kUsage);
}

}  // namespace roboclean::cli
