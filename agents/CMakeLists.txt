# The pure core: domain types, ports, estimates and the contract net. No I/O here.
roboclean_component(agents DIR agents PURE
  USES base
  SOURCES
    allergen_tasks.cpp
    estimates.cpp
    allocator_agent.cpp
    allocator_recontract.cpp
    bid_strategy.cpp
    deadline_risk.cpp
    factory_map.cpp
    grid.cpp
    in_process_bus.cpp
    pathfinding.cpp
    robot_agent.cpp
    robot_agent_commands.cpp
    robot_agent_doubt.cpp
    robot_agent_exchange.cpp
    robot_agent_manager.cpp
    robot_agent_preempt.cpp
    robot_status.cpp
    task.cpp
    zone.cpp
  LINKS fmt::fmt)
