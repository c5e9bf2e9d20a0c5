# The spectral half of nir_sensor: pipeline, classifier, model file.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
roboclean_component(nir_spectral DIR nir_sensor/spectral
  USES base
  SOURCES
    allergen_model.cpp
    chi_square.cpp
    evaluation.cpp
    model_file.cpp
    model_selection.cpp
    pca_lda.cpp
    preprocess.cpp
    references.cpp
    savgol.cpp
    spectra_csv.cpp
    spectrum.cpp
  LINKS Eigen3::Eigen nlohmann_json::nlohmann_json)
