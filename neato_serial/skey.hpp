// The key the D series' hidden SetEvent command must carry: derived from the robot's serial MAC
// (GetVersion's Serial Number row) by an RC4 keystream over a fixed seed, as the Neato app did.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace roboclean::neato_serial {

// 25 lowercase hex digits for a 12-character MAC; nullopt for anything else.
std::optional<std::string> set_event_key(std::string_view serial_mac);

}  // namespace roboclean::neato_serial
