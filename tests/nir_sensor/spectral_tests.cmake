# Tests of the spectral pipeline and the allergen classifier (included from tests/CMakeLists.txt).
roboclean_test(nir_spectral_test
  SOURCES nir_sensor/spectral_test.cpp nir_sensor/allergen_model_test.cpp
  DEPS roboclean_nir_spectral roboclean_nir_link)
add_dependencies(nir_spectral_test roboclean)

# Real data: pls's data sets exported once per test run, then scipy's outputs on them. scipy
# lives in Debian's own python3, not the first python3 on PATH (see the NIR reference, 2.9).
find_program(ROBOCLEAN_RSCRIPT Rscript)
if(NOT ROBOCLEAN_RSCRIPT)
  set(ROBOCLEAN_RSCRIPT Rscript)  # the fixture then fails, naming the missing tool
endif()
set(ROBOCLEAN_DEBIAN_PYTHON /usr/bin/python3 CACHE FILEPATH "python3 with python3-scipy")
set(NIR_DATA_DIR ${PROJECT_BINARY_DIR}/nir-data)
add_test(NAME nir_export_pls_data
         COMMAND ${ROBOCLEAN_RSCRIPT} ${CMAKE_CURRENT_SOURCE_DIR}/nir_sensor/export_pls_data.R
                 ${NIR_DATA_DIR})
set_tests_properties(nir_export_pls_data PROPERTIES FIXTURES_SETUP nir_pls_data TIMEOUT 60)
add_test(NAME nir_scipy_reference
         COMMAND ${ROBOCLEAN_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/nir_sensor/scipy_reference.py
                 ${NIR_DATA_DIR})
set_tests_properties(nir_scipy_reference PROPERTIES
  FIXTURES_SETUP nir_data FIXTURES_REQUIRED nir_pls_data TIMEOUT 60)
roboclean_test(nir_spectral_data_test
  SOURCES nir_sensor/spectral_data_test.cpp
  DEPS roboclean_nir_spectral nlohmann_json::nlohmann_json
  FIXTURE nir_data)
add_dependencies(nir_spectral_data_test roboclean)
