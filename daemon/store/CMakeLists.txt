# Durable state: tasks with their history, zones, allergen alerts, the event log (SQLite).
roboclean_component(store DIR daemon/store
  USES agents base
  SOURCES sqlite.cpp sqlite_store.cpp
  LINKS PkgConfig::SQLITE3)
