# The bottom: errors as values, time, the clock and executor ports with their real and virtual
# implementations, listen addresses, the version, file helpers and the per-component loggers.
# The loggers write to the journal under systemd (sd_journal_send).
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET GLOBAL libsystemd)
roboclean_component(base DIR base PURE
  SOURCES
    caught.cpp
    endpoint.cpp
    files.cpp
    logging.cpp
    real_executor.cpp
    result.cpp
    time.cpp
    version.cpp
    virtual_executor.cpp
  LINKS fmt::fmt spdlog::spdlog PkgConfig::LIBSYSTEMD Threads::Threads)
set_source_files_properties(version.cpp PROPERTIES
  COMPILE_DEFINITIONS ROBOCLEAN_VERSION="${PROJECT_VERSION}")
