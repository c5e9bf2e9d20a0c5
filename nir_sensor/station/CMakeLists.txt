# One sensor's loop over both halves (scans in, allergen hits out), its config entry, and the
# factory that makes its transport.
roboclean_component(nir_station DIR nir_sensor/station
  USES nir_link nir_spectral agents base serial
  SOURCES
    sensor_station.cpp
    transport_factory.cpp
  LINKS Threads::Threads)
