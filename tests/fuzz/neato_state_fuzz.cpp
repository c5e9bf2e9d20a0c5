// Robot state replies (neato_client/state_parser): any JSON gets a state or an error.
#include <nlohmann/json.hpp>

#include "neato_client/state_parser.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  auto reply = nlohmann::json::parse(fuzz::as_text(data, size), nullptr, false);
  if (reply.is_discarded()) return 0;
  auto state = neato::parse_state(reply, "OPS-FUZZ");
  if (state) {
    (void)neato::describe_code(state->status.error);
    (void)neato::describe_code(state->status.alert);
  }
  return 0;
}
