# The systemd unit, sysusers and tmpfiles files, and the Debian package (cpack -G DEB).
option(ROBOCLEAN_INSTALL_SYSTEMD "Install the systemd unit, sysusers and tmpfiles files" ON)
set(ROBOCLEAN_UNITDIR "/lib/systemd/system" CACHE PATH "Where the unit is installed")
set(ROBOCLEAN_SYSUSERSDIR "/usr/lib/sysusers.d" CACHE PATH "Where the sysusers file goes")
set(ROBOCLEAN_TMPFILESDIR "/usr/lib/tmpfiles.d" CACHE PATH "Where the tmpfiles file goes")
set(ROBOCLEAN_DATADIR "${CMAKE_INSTALL_FULL_DATADIR}/roboclean")
set(ROBOCLEAN_DOCDIR "${CMAKE_INSTALL_FULL_DOCDIR}")

# The installed unit, and a copy that runs the build tree's binary for systemd-analyze tests.
set(ROBOCLEAN_SBINDIR "${CMAKE_INSTALL_FULL_SBINDIR}")
configure_file(robocleand.service.in ${CMAKE_CURRENT_BINARY_DIR}/robocleand.service @ONLY)
set(ROBOCLEAN_SBINDIR "${PROJECT_BINARY_DIR}/daemon")
configure_file(robocleand.service.in ${CMAKE_CURRENT_BINARY_DIR}/test/robocleand.service @ONLY)

# /etc/roboclean/roboclean.toml: the simulator example, pointing at the installed map and zones.
file(READ ${PROJECT_SOURCE_DIR}/config/roboclean.sim.toml sim_config)
string(REPLACE "map = \"factory.map\"" "map = \"${ROBOCLEAN_DATADIR}/factory.map\"" sim_config
       "${sim_config}")
string(REPLACE "zones_file = \"factory.zones.toml\""
       "zones_file = \"${ROBOCLEAN_DATADIR}/factory.zones.toml\"" sim_config "${sim_config}")
string(REPLACE "model = \"nir/allergen-model.json\""
       "model = \"${ROBOCLEAN_DATADIR}/nir/allergen-model.json\"" sim_config "${sim_config}")
string(REPLACE "emulator_library = \"nir\"" "emulator_library = \"${ROBOCLEAN_DATADIR}/nir\""
       sim_config "${sim_config}")
string(REPLACE "static_dir = \"../dashboard\"" "static_dir = \"${ROBOCLEAN_DATADIR}/www\""
       sim_config "${sim_config}")
string(REPLACE "step_period = \"100ms\"" "step_period = \"1s\"" sim_config "${sim_config}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/roboclean.toml "${sim_config}")

if(ROBOCLEAN_INSTALL_SYSTEMD)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/robocleand.service DESTINATION ${ROBOCLEAN_UNITDIR})
  install(FILES roboclean.sysusers DESTINATION ${ROBOCLEAN_SYSUSERSDIR} RENAME roboclean.conf)
  install(FILES roboclean.tmpfiles DESTINATION ${ROBOCLEAN_TMPFILESDIR} RENAME roboclean.conf)
endif()
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/roboclean.toml DESTINATION /etc/roboclean)
install(FILES ${PROJECT_SOURCE_DIR}/config/factory.map ${PROJECT_SOURCE_DIR}/config/factory.zones.toml
              ${PROJECT_SOURCE_DIR}/config/paper-10x10.map
        DESTINATION ${CMAKE_INSTALL_DATADIR}/roboclean)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/nir DESTINATION ${CMAKE_INSTALL_DATADIR}/roboclean)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/roboclean
        OPTIONAL)
install(FILES ${PROJECT_SOURCE_DIR}/config/roboclean.sim.toml ${PROJECT_SOURCE_DIR}/config/roboclean.neato.toml
              ${PROJECT_SOURCE_DIR}/config/factory.map ${PROJECT_SOURCE_DIR}/config/factory.zones.toml
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/dashboard/ DESTINATION ${CMAKE_INSTALL_DATADIR}/roboclean/www)

configure_file(postinst.in ${CMAKE_CURRENT_BINARY_DIR}/debian/postinst @ONLY)
configure_file(prerm.in ${CMAKE_CURRENT_BINARY_DIR}/debian/prerm @ONLY)
configure_file(postrm.in ${CMAKE_CURRENT_BINARY_DIR}/debian/postrm @ONLY)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME roboclean)
set(CPACK_PACKAGE_VENDOR "RoboClean")
set(CPACK_PACKAGE_CONTACT "RoboClean maintainers <roboclean@example.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Fleet controller for robot vacuum cleaners in food factories")
set(CPACK_PACKAGING_INSTALL_PREFIX "${CMAKE_INSTALL_PREFIX}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    "${CMAKE_CURRENT_SOURCE_DIR}/conffiles;${CMAKE_CURRENT_BINARY_DIR}/debian/postinst;${CMAKE_CURRENT_BINARY_DIR}/debian/prerm;${CMAKE_CURRENT_BINARY_DIR}/debian/postrm")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
