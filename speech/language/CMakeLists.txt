# The command language shared by voice, the text endpoint, the dashboard and the CLI: text in,
# an Intent out, and the JSGF grammar the recogniser listens with. Pure: no I/O, no clock.
roboclean_component(speech_language DIR speech/language PURE
  USES agents base
  SOURCES grammar.cpp intent.cpp parser.cpp spoken_time.cpp words.cpp zone_match.cpp
  LINKS fmt::fmt)
