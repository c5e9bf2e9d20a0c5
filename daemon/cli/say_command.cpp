// roboclean say "…": a sentence in the command language, sent to robocleand's /api/v1/speech;
// prints the reply (what was done). Exit 0 when understood, 1 when not.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "daemon/cli/api_client.hpp"
#include "daemon/cli/commands.hpp"

namespace roboclean::cli {

int say_command(Args& args) {
  static const std::string usage =
      "usage: roboclean say \"SENTENCE\" [--session NAME] [--api URL | --socket PATH] "
      "[--token-file PATH] [--json]";
  ApiClient api = ApiClient::from_args(args);
  bool as_json = args.flag("--json");
  auto session = args.value("--session");
  std::string sentence;
  while (auto word = args.next_positional())
    sentence += (sentence.empty() ? "" : " ") + *word;
  if (sentence.empty()) args.error("say: a SENTENCE is required (\"clean line two urgently\")");
  args.finish();
  if (!args.ok()) return usage_error(args, usage.c_str());
  nlohmann::json body = {{"phrase", sentence}};
  if (session) body["session"] = *session;
  auto r = api.post("/api/v1/speech", body);
  // Not understood is a failure too (for scripts); the reply is printed either way.
  const bool understood = r && r->status < 400 && r->body.value("understood", false);
  int code = show(std::move(r), as_json, [](const nlohmann::json& reply) {
    std::cout << reply.value("reply", std::string()) << "\n";
  });
  return code != kExitOk ? code : (understood ? kExitOk : kExitFailure);
}

}  // namespace roboclean::cli
