# The bottom: errors as values, time, the clock and executor ports with their real and virtual
# implementations, file helpers and the per-component loggers.
roboclean_component(base DIR base PURE
  SOURCES
    files.cpp
    logging.cpp
    real_executor.cpp
    result.cpp
    time.cpp
    virtual_executor.cpp
  LINKS fmt::fmt spdlog::spdlog Threads::Threads)
