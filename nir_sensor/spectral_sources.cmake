# The spectral half of nir_sensor: pipeline, classifier, model file (paths relative to nir_sensor/).
set(NIR_SPECTRAL_SOURCES ${NIR_SPECTRAL_SOURCES}
  spectral/allergen_model.cpp
  spectral/model_file.cpp
  spectral/pca_lda.cpp
  spectral/preprocess.cpp
  spectral/references.cpp
  spectral/savgol.cpp
  spectral/spectra_csv.cpp
  spectral/spectrum.cpp)
set(NIR_SPECTRAL_DEPS ${NIR_SPECTRAL_DEPS} nlohmann_json::nlohmann_json)
