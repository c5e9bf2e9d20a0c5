// The bundled model factory (config/factory.map), parsed, for tests that need a real floor.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "agents/factory_map.hpp"
#include "base/files.hpp"

namespace roboclean::testing {

inline FactoryMap bundled_factory_map() {
  auto text = read_text_file(std::string(ROBOCLEAN_SOURCE_DIR) + "/config/factory.map");
  EXPECT_TRUE(text) << text.error().message;
  auto map = parse_factory_map(text.value_or(""), "config/factory.map");
  EXPECT_TRUE(map) << map.error().message;
  return map.value_or(FactoryMap{});
}

}  // namespace roboclean::testing
