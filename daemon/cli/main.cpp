// roboclean: the operator's command-line tool.
#include <cstring>
#include <iostream>
#include <string_view>

#include "daemon/cli/commands.hpp"

namespace roboclean::cli {

int usage_error(const Args& args, const char* usage) {
  for (const auto& e : args.errors())
    std::cerr << "roboclean: " << e << "\n";
  std::cerr << usage << "\n";
  return kExitCliUsage;
}

namespace {

constexpr const char* kTopUsage =
    "usage: roboclean COMMAND ...\n"
    "commands:\n"
    "  map check FILE [--zones ZONES]       validate a factory map (and its zones)\n"
    "  map estimate FILE --robot I --zone X Y X1 Y1 [--json]\n"
    "                                       the paper's MoveTime and CleanTime\n"
    "  scenario run FILE [--until all-done|allocated|STEP] [--strategy NAME] [--json]\n"
    "                                       run a scenario in virtual time on the simulator\n"
    "  bench allocation [--json] [--only NAME]\n"
    "                                       compare the bid strategies on a seeded family\n"
    "  bench optimum [--count N] [--first SEED] [--json]\n"
    "                                       the strategies' makespan over the exhaustive optimum\n"
    "  bench serial [--count N] [--time-scale X]\n"
    "                                       zones cleaned by the neato_serial backend on emulated "
    "Botvacs\n"
    "  nir emulate [--pty | --listen PATH] [--material NAME] [--library DIR] [--noise X] [--seed "
    "N]\n"
    "                                       a NIRONE sensor emulator on a pty or socket\n"
    "  nir scan --tty PATH [--json]         read one (raw) spectrum from a sensor\n"
    "  nir train --csv FILE -o MODEL ...    train the allergen classifier on labelled spectra\n"
    "  nir classify --model MODEL --csv FILE [--json]\n"
    "                                       classify spectra, with accuracy if labelled\n"
    "  nir evaluate --csv TRAIN (--test FILE | --cv K) [--json]\n"
    "                                       confusion matrix, refusals, open-set check\n"

    "  sim serve --map FILE [--zones ZONES] --port N [--tls-cert C --tls-key K]\n"
    "            [--credentials-out FILE]   a Neato-compatible HTTPS cloud on the simulator\n"
    "  sim valetudo --map FILE [--port N]   Valetudo-compatible robots on the simulator\n"
    "  sim serial --map FILE [--robot N] [--link PATH] [--time-scale X] [--drop X,Y[,MM]]\n"
    "                                       an emulated Botvac's serial console on a pty\n"
    "  neato-serial probe DEVICE [--lds-wait MS]\n"
    "                                       read-only checks of a Botvac on its serial console\n"
    "  valetudo calibrate ROBOT [--config FILE] [--check]\n"
    "                                       a Valetudo robot's frame, and the fit's residuals\n"
    "operator commands (a running robocleand; [--api URL | --socket PATH] [--token-file F] "
    "[--json]):\n"
    "  status                               the service, robots, tasks and alerts in brief\n"
    "  robots                               each robot: agent, state, charge, its task list\n"
    "  robot ID COMMAND [--by NAME]         pause, resume, stop, send_to_base, find_me,\n"
    "                                       out_of_service, return_to_service, bin_emptied\n"
    "  zones [list]                         the cleaning zones\n"
    "  zones add --rect X0 Y0 X1 Y1 [--name N] [--aliases \"A; B\"] | zones set ID [...] |\n"
    "  zones delete ID                      change them (PUT/POST/DELETE /api/v1/zones)\n"
    "  tasks [list [--state S] [--zone Z] [--robot R] [--origin O]]\n"
    "  tasks add ZONE [--within 2h | --deadline HH:MM] [--priority N] [--note TEXT]\n"
    "  tasks change ID [--priority N] [--within 2h | --deadline HH:MM]\n"
    "  tasks cancel ID\n"
    "  alerts [list [--open]] | alerts ack ID [--note TEXT]\n"
    "  record export [--from T] [--to T] [--format csv|json] [-o FILE]\n"
    "                                       the hygiene record (default: the last 7 days)\n"
    "  say \"SENTENCE\" [--session NAME]       a command in words: \"clean line two urgently\"\n";

struct Group {
  std::string_view name;
  int (*run)(Args&);
};

constexpr Group kGroups[] = {
    {"map", map_command},
    {"scenario", scenario_command},
    {"bench", bench_command},
    {"nir", nir_command},
    {"sim", sim_command},
    {"status", status_command},
    {"robots", robots_command},
    {"robot", robot_command},
    {"zones", zones_command},
    {"tasks", tasks_command},
    {"alerts", alerts_command},
    {"say", say_command},
    {"record", record_command},
    {"valetudo", valetudo_command},
    {"neato-serial", neato_serial_command},
};

}  // namespace
}  // namespace roboclean::cli

int main(int argc, char** argv) {
  using namespace roboclean::cli;
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "help") == 0) {
    std::cout << kTopUsage;
    return argc < 2 ? kExitCliUsage : kExitOk;
  }
  for (const Group& g : kGroups) {
    if (g.name == argv[1]) {
      Args args(argc, argv, 2);
      return g.run(args);
    }
  }
  std::cerr << "roboclean: unknown command '" << argv[1] << "'\n" << kTopUsage;
  return kExitCliUsage;
}
