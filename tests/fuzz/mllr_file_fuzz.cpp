// The speaker adaptation transform check (speech/voice/mllr_file) against the en-us model's
// streams, and against the streams its first line gives read as a -svspec: it must return and
// never read past the text, and every stream size it makes must be positive.
#include <cstdlib>

#include "speech/voice/mllr_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean::speech;
  const std::string_view text = roboclean::fuzz::as_text(data, size);
  (void)check_mllr(text, "fuzz.mllr", {13, 13, 13});
  // The first line, read as a -svspec: the streams to check the rest against.
  std::string_view first = text.substr(0, text.find('\n'));
  if (auto sizes = stream_sizes_of(first, 39)) {
    for (int s : *sizes)
      if (s <= 0) std::abort();
    (void)check_mllr(text.substr(first.size()), "fuzz.mllr", *sizes);
  }
  return 0;
}
