# Adapter: NIRONE sensors in three parts: the link (transports, protocol, emulator; sd-bus, tty,
# RFCOMM), the spectral side (pipeline, classifier, model file; Eigen), and the station that
# joins them into one sensor's loop, with the transport factory.
add_subdirectory(link)
add_subdirectory(spectral)
add_subdirectory(station)
