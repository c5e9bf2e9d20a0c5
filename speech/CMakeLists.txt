# The speech interface: the command language (pure) and the offline voice front end.
add_subdirectory(language)
add_subdirectory(voice)
