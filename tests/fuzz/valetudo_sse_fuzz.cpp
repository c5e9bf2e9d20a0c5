// A Valetudo robot's state stream (text/event-stream): the bytes in the chunks the input's
// separators make, each event's data read as attributes and mapped to a status. Any bytes must
// give events or an error, never an exception or undefined behaviour.
#include "tests/fuzz/fuzz_support.hpp"
#include "valetudo_client/attribute_follower.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  valetudo::SseParser parser(4096);
  const auto take = [](const valetudo::SseEvent& e) {
    if (e.type != "StateAttributesUpdated") return;
    if (auto a = valetudo::parse_attribute_event(e.data, "robot 1")) (void)to_status(*a);
  };
  for (std::string_view chunk : fuzz::split_parts(fuzz::as_text(data, size)))
    if (!parser.feed(chunk, take)) break;  // the stream would be dropped here
  return 0;
}
