cmake_minimum_required(VERSION 3.25)
project(roboclean VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(ROBOCLEAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROBOCLEAN_WERROR "Treat compiler warnings in our own code as errors (CI, developers)" OFF)
option(ROBOCLEAN_TSAN "Build with ThreadSanitizer (tools/tsan.sh runs the threaded suites)" OFF)
option(ROBOCLEAN_BUILD_TESTS "Build the test suite" ON)
option(ROBOCLEAN_BUILD_BENCH "Build the benchmarks" ON)
option(ROBOCLEAN_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only; tools/fuzz.sh)" OFF)

include(GNUInstallDirs)

# Warnings in our own code only; errors only where we choose (CI, developers): a user's or
# packager's compiler may know warnings ours does not.
set(ROBOCLEAN_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-qual
    -Wimplicit-fallthrough)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false positives through std::expected and std::optional, and -Wrestrict
  # ones inside std::string at -O3 (GCC bug 105329).
  list(APPEND ROBOCLEAN_WARNINGS -Wno-maybe-uninitialized -Wno-restrict)
endif()
if(ROBOCLEAN_WERROR)
  list(APPEND ROBOCLEAN_WARNINGS -Werror)
endif()
if(ROBOCLEAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ROBOCLEAN_TSAN)
  # TSan cannot share a process with ASan.
  if(ROBOCLEAN_SANITIZE)
    message(FATAL_ERROR "ROBOCLEAN_TSAN and ROBOCLEAN_SANITIZE are mutually exclusive")
  endif()
  add_compile_options(-fsanitize=thread -O1 -g1 -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

if(ROBOCLEAN_FUZZ)
  include(cmake/fuzz.cmake)
endif()

include(cmake/components.cmake)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)

# Bottom up: each component uses only those above it here.
add_subdirectory(base)
add_subdirectory(agents)
add_subdirectory(simulator_backend)
add_subdirectory(neato_client)
add_subdirectory(valetudo_client)
add_subdirectory(mqtt_client)
add_subdirectory(serial_link)
add_subdirectory(neato_serial)
add_subdirectory(nir_sensor)
add_subdirectory(speech)
add_subdirectory(daemon)
add_subdirectory(systemd)
roboclean_write_component_graph()

# Tests and benchmarks include their helpers as "tests/...": a root that holds tests/ alone.
set(ROBOCLEAN_TEST_INCLUDE_ROOT ${ROBOCLEAN_INCLUDE_ROOTS}/tests)
file(MAKE_DIRECTORY ${ROBOCLEAN_TEST_INCLUDE_ROOT})
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/tests ${ROBOCLEAN_TEST_INCLUDE_ROOT}/tests SYMBOLIC)
if(ROBOCLEAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROBOCLEAN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ROBOCLEAN_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
