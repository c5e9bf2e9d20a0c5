# robocleand's configuration: TOML with drop-ins, validated once into the settings structs of the
# components it configures, every error with file:line:column; zones files; secrets.
roboclean_component(config DIR daemon/config
  USES agents base api mqtt neato neato_serial simulator nir_station valetudo
  SOURCES
    config_backend.cpp
    config_load.cpp
    config_mqtt.cpp
    config_parse.cpp
    config_reader.cpp
    config_speech.cpp
    secrets.cpp
    toml_errors.cpp
    zones_file.cpp
  LINKS tomlplusplus::tomlplusplus)
