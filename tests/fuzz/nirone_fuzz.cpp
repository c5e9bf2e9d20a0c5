// The NIRONE client over a scripted transport (nir_sensor/link/nirone_client): the text replies
// (identity, limits, vector, averaging, measurement time, lamp, scan, temperature) and the
// float32 block. The first byte sets the point count (1..16, so blocks stay small); each write
// of the client makes the next part of the input readable; none left: a timeout, as from a
// silent sensor. Any reply must give a value or an error.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "base/clock.hpp"
#include "nir_sensor/link/nirone_client.hpp"
#include "tests/fuzz/scripted_link.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  if (size == 0) return 0;
  fuzz::SteppingClock clock;
  fuzz::ScriptedLink link(fuzz::as_text(data + 1, size - 1));
  nir::NironeConfig config;
  config.points = 1 + data[0] % 16;
  nir::NironeClient client(link, clock, config);
  for (int round = 0; round < 3; ++round) {
    if (!client.connect()) continue;
    auto scan = client.scan(round != 1);
    if (scan) {
      if (scan->values.size() != client.wavelengths().size()) std::abort();
      for (float v : scan->values)
        if (!std::isfinite(v)) std::abort();
    }
    (void)client.temperature();
  }
  return 0;
}
