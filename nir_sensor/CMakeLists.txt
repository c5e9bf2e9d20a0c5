# Adapter: NIRONE sensors (transports, protocol), the spectral pipeline and the allergen classifier.
# Two source lists, so the link side and the spectral side can grow independently.
set(NIR_LINK_SOURCES)
set(NIR_SPECTRAL_SOURCES)
set(NIR_LINK_DEPS)
set(NIR_SPECTRAL_DEPS)
include(link_sources.cmake OPTIONAL)
include(spectral_sources.cmake OPTIONAL)
if(NIR_LINK_SOURCES OR NIR_SPECTRAL_SOURCES)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  pkg_check_modules(SDBUSCPP REQUIRED IMPORTED_TARGET sdbus-c++)
  roboclean_component(roboclean_nir
    SOURCES ${NIR_LINK_SOURCES} ${NIR_SPECTRAL_SOURCES}
    DEPS roboclean_agents Eigen3::Eigen PkgConfig::SDBUSCPP nlohmann_json::nlohmann_json
      Threads::Threads ${NIR_LINK_DEPS} ${NIR_SPECTRAL_DEPS})
endif()
