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
option(ROBOCLEAN_TSAN "Build with ThreadSanitizer (tools/tsan.sh runs the threaded suites)" OFF)
option(ROBOCLEAN_BUILD_TESTS "Build the test suite" ON)
option(ROBOCLEAN_BUILD_BENCH "Build the benchmarks" ON)

include(GNUInstallDirs)

# Warnings are errors in our own code only.
set(ROBOCLEAN_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-qual
    -Wimplicit-fallthrough -Werror
    # GCC 12 reports false positives through std::expected and std::optional.
    -Wno-maybe-uninitialized)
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
  add_compile_options(-fsanitize=thread -O1 -g -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Every component library: roboclean_component(<name> SOURCES ... DEPS ...)
function(roboclean_component name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${ROBOCLEAN_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)

add_subdirectory(agents)
add_subdirectory(simulator_backend)
add_subdirectory(neato_client)
add_subdirectory(nir_sensor)
add_subdirectory(daemon)
add_subdirectory(systemd)

if(ROBOCLEAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROBOCLEAN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
