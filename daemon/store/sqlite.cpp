#include "daemon/store/sqlite.hpp"

#include <fmt/format.h>

namespace roboclean::store {

Errc errc_for(int rc) {
  switch (rc & 0xff) {
    case SQLITE_FULL:  // the disk (or max_page_count) is full: try again once space is freed
      return Errc::Offline;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Errc::Timeout;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return Errc::Protocol;
    default:
      return Errc::Io;
  }
}

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  if (int rc = sqlite3_prepare_v2(db, sql.data(), int(sql.size()), &stmt_, nullptr);
      rc != SQLITE_OK) {
    errc_ = errc_for(rc);
    error_ = fmt::format("sqlite: {} in \"{}\"", sqlite3_errmsg(db), sql);
    stmt_ = nullptr;
  }
}

Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

Statement& Statement::bind(int index, int64_t value) {
  if (stmt_ != nullptr) sqlite3_bind_int64(stmt_, index, value);
  return *this;
}

Statement& Statement::bind(int index, double value) {
  if (stmt_ != nullptr) sqlite3_bind_double(stmt_, index, value);
  return *this;
}

Statement& Statement::bind(int index, std::string_view value) {
  if (stmt_ != nullptr) {
    sqlite3_bind_text(stmt_, index, value.data(), int(value.size()), SQLITE_TRANSIENT);
  }
  return *this;
}

Statement& Statement::bind_null(int index) {
  if (stmt_ != nullptr) sqlite3_bind_null(stmt_, index);
  return *this;
}

Result<bool> Statement::step() {
  if (stmt_ == nullptr) return fail(errc_, error_);
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return fail(errc_for(rc), fmt::format("sqlite: {}", sqlite3_errmsg(db_)));
}

Result<void> Statement::run() {
  for (;;) {
    auto r = step();
    if (!r) return std::unexpected(r.error());
    if (!*r) return {};
  }
}

std::string Statement::text(int column) const {
  const unsigned char* p = sqlite3_column_text(stmt_, column);
  return p != nullptr ? std::string(reinterpret_cast<const char*>(p)) : std::string();
}

Result<Database> Database::open(const std::string& path) {
  sqlite3* db = nullptr;
  int rc = sqlite3_open_v2(
      path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    std::string message = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return fail(Errc::Io, fmt::format("{}: cannot open the database: {}", path, message));
  }
  sqlite3_busy_timeout(db, 5000);
  return Database(db);
}

Database::~Database() {
  if (db_ != nullptr) sqlite3_close(db_);
}

Result<void> Database::exec(std::string_view sql) {
  char* message = nullptr;
  std::string text(sql);
  if (int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &message); rc != SQLITE_OK) {
    std::string m = message != nullptr ? message : "unknown error";
    sqlite3_free(message);
    return fail(errc_for(rc), fmt::format("sqlite: {}", m));
  }
  return {};
}

}  // namespace roboclean::store
