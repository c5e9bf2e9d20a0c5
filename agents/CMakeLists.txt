# The pure core: domain types, ports, estimates and (later) the contract net. No I/O here.
find_package(fmt REQUIRED)
roboclean_component(roboclean_agents
  SOURCES
    estimates.cpp
    factory_map.cpp
    grid.cpp
    pathfinding.cpp
    result.cpp
    robot_status.cpp
    task.cpp
    virtual_executor.cpp
    zone.cpp
  DEPS fmt::fmt)
