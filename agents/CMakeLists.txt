# The pure core: domain types, ports, estimates and (later) the contract net. No I/O here.
find_package(fmt REQUIRED)
roboclean_component(roboclean_agents
  SOURCES
    allergen_tasks.cpp
    estimates.cpp
    allocator_agent.cpp
    bid_strategy.cpp
    factory_map.cpp
    grid.cpp
    in_process_bus.cpp
    pathfinding.cpp
    result.cpp
    robot_agent.cpp
    robot_status.cpp
    task.cpp
    version.cpp
    virtual_executor.cpp
    zone.cpp
  DEPS fmt::fmt)
set_source_files_properties(version.cpp PROPERTIES
  COMPILE_DEFINITIONS ROBOCLEAN_VERSION="${PROJECT_VERSION}")
