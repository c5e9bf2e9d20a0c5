# The daemon's components, and the two programs built from them. Each folder is a library.
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
add_subdirectory(store)
add_subdirectory(api)
add_subdirectory(mqtt)
add_subdirectory(config)
add_subdirectory(scenario)
add_subdirectory(service)
add_subdirectory(cli)

# Thin mains; both land in <build>/daemon/.
roboclean_executable(robocleand MAIN daemon/robocleand_main.cpp USES service)
roboclean_executable(roboclean MAIN daemon/cli/main.cpp USES cli)
install(TARGETS roboclean RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS robocleand RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
