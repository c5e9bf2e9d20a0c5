# Adapter: the simulated factory behind the RobotBackend port.
roboclean_component(roboclean_simulator
  SOURCES sim_world.cpp simulator_backend.cpp
  DEPS roboclean_agents)
