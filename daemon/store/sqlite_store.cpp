// Store on SQLite: WAL journal; synchronous=NORMAL (a commit survives kill -9) and FULL for the
// writes the caller acknowledges (a commit survives a power cut before the caller replies);
// schema versioned through PRAGMA user_version with one migration per version.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <array>
#include <nlohmann/json.hpp>

#include "daemon/store/sqlite.hpp"
#include "daemon/store/store.hpp"

namespace roboclean::store {
namespace {

// Migration i takes the schema from version i to i + 1. Never edit a released one; add another.
constexpr std::array<const char*, kSchemaVersion> kMigrations = {
    R"(CREATE TABLE tasks(
         id INTEGER PRIMARY KEY, zone INTEGER NOT NULL, deadline_ms INTEGER NOT NULL,
         priority INTEGER NOT NULL, origin TEXT NOT NULL, arrival INTEGER NOT NULL,
         state TEXT NOT NULL, manager INTEGER, robot INTEGER, submitted_ms INTEGER NOT NULL,
         started_ms INTEGER, finished_ms INTEGER, auctions INTEGER NOT NULL DEFAULT 0,
         note TEXT NOT NULL DEFAULT '');
       CREATE INDEX tasks_state ON tasks(state);
       CREATE TABLE task_history(
         id INTEGER PRIMARY KEY, task INTEGER NOT NULL REFERENCES tasks(id),
         at_ms INTEGER NOT NULL, state TEXT NOT NULL, robot INTEGER);
       CREATE TABLE zones(
         id INTEGER PRIMARY KEY, name TEXT NOT NULL, aliases TEXT NOT NULL,
         x0 INTEGER NOT NULL, y0 INTEGER NOT NULL, x1 INTEGER NOT NULL, y1 INTEGER NOT NULL,
         removed INTEGER NOT NULL DEFAULT 0);
       CREATE TABLE alerts(
         id INTEGER PRIMARY KEY, at_ms INTEGER NOT NULL, sensor TEXT NOT NULL,
         allergen TEXT NOT NULL, confidence REAL NOT NULL, robot INTEGER, zone INTEGER,
         task INTEGER, acknowledged_ms INTEGER, acknowledged_by TEXT NOT NULL DEFAULT '');
       CREATE TABLE events(
         id INTEGER PRIMARY KEY, at_ms INTEGER NOT NULL, kind TEXT NOT NULL,
         data TEXT NOT NULL);)",
    R"(CREATE INDEX task_history_task ON task_history(task);
       CREATE INDEX alerts_open ON alerts(acknowledged_ms);)",
    // 3: the note left with an acknowledgement, the evidence of an alert, who asked for a task
    // and its zone at the time (the hygiene record), and the record's time windows.
    R"(ALTER TABLE alerts ADD COLUMN acknowledged_note TEXT NOT NULL DEFAULT '';
       ALTER TABLE alerts ADD COLUMN evidence TEXT NOT NULL DEFAULT '';
       CREATE TABLE task_requests(
         task INTEGER PRIMARY KEY, client TEXT NOT NULL DEFAULT '', zone_name TEXT,
         x0 INTEGER, y0 INTEGER, x1 INTEGER, y1 INTEGER);
       CREATE INDEX tasks_submitted ON tasks(submitted_ms);
       CREATE INDEX alerts_at ON alerts(at_ms);)",
    // 4: the one robot a task was asked of ("robot 2, clean line 2"); NULL: any robot.
    R"(ALTER TABLE tasks ADD COLUMN requested INTEGER;)",
    // 5: the robots taken out of service, so that a restart does not put them back to work.
    R"(CREATE TABLE out_of_service(
         robot INTEGER PRIMARY KEY, by TEXT NOT NULL, since_ms INTEGER NOT NULL);)",
    // 6: urgent work first: how often a task was suspended, how much of its sweep was done
    // then, and whether an operator forbade suspending it.
    R"(ALTER TABLE tasks ADD COLUMN suspensions INTEGER NOT NULL DEFAULT 0;
       ALTER TABLE tasks ADD COLUMN swept INTEGER NOT NULL DEFAULT 0;
       ALTER TABLE tasks ADD COLUMN interruptible INTEGER NOT NULL DEFAULT 1;)",
    // 7: time to contain: when an alert's task began and when its zone was done.
    R"(ALTER TABLE alerts ADD COLUMN contained_ms INTEGER;
       ALTER TABLE alerts ADD COLUMN cleaned_ms INTEGER;
       CREATE INDEX alerts_task ON alerts(task);)",
};

constexpr int64_t kEventsKept = 100'000;

int64_t ms(TimePoint t) {
  return t.time_since_epoch().count();
}
TimePoint at_ms(int64_t v) {
  return TimePoint(Duration(v));
}
std::optional<int64_t> opt_ms(const std::optional<TimePoint>& t) {
  return t ? std::optional<int64_t>(ms(*t)) : std::nullopt;
}
std::optional<TimePoint> opt_tp(const std::optional<int64_t>& v) {
  return v ? std::optional<TimePoint>(at_ms(*v)) : std::nullopt;
}

constexpr const char* kTaskColumns =
    "id, zone, deadline_ms, priority, origin, arrival, state, manager, robot, submitted_ms, "
    "started_ms, finished_ms, auctions, note, requested, suspensions, swept, interruptible";
constexpr int kTaskColumnCount = 18;  // read_task's; what a join adds comes after

// kTaskColumns, each named as a column of @p table (for joins).
std::string task_columns_of(std::string_view table) {
  std::string out;
  std::string_view rest = kTaskColumns;
  while (!rest.empty()) {
    size_t comma = rest.find(", ");
    out += fmt::format("{}{}.{}", out.empty() ? "" : ", ", table, rest.substr(0, comma));
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 2);
  }
  return out;
}

TaskRecord read_task(const Statement& s) {
  TaskRecord r;
  r.task.id = s.integer(0);
  r.task.zone = s.integer(1);
  r.task.deadline = at_ms(s.integer(2));
  r.task.priority = int32_t(s.integer(3));
  r.task.origin = task_origin_from_string(s.text(4)).value_or(TaskOrigin::Operator);
  r.task.arrival = uint64_t(s.integer(5));
  r.task.state = task_state_from_string(s.text(6)).value_or(TaskState::Queued);
  if (auto v = s.optional(7)) r.manager = RobotId(*v);
  if (auto v = s.optional(8)) r.robot = RobotId(*v);
  r.submitted = at_ms(s.integer(9));
  r.started = opt_tp(s.optional(10));
  r.finished = opt_tp(s.optional(11));
  r.auctions = int32_t(s.integer(12));
  r.note = s.text(13);
  if (auto v = s.optional(14)) r.requested = RobotId(*v);
  r.suspensions = int32_t(s.integer(15));
  r.swept = int32_t(s.integer(16));
  r.task.interruptible = s.integer(17) != 0;
  return r;
}

class SqliteStore final : public Store {
 public:
  explicit SqliteStore(Database db) : db_(std::move(db)) {}

  Result<void> migrate() {
    Statement v = db_.prepare("PRAGMA user_version");
    auto row = v.step();
    if (!row) return std::unexpected(row.error());
    int64_t version = v.integer(0);
    if (version > kSchemaVersion) {
      return fail(Errc::Invalid, fmt::format("database schema version {} is newer than this "
                                             "robocleand ({}); refusing to touch it",
                                             version, kSchemaVersion));
    }
    for (int64_t i = version; i < kSchemaVersion; ++i) {
      std::string sql = fmt::format("BEGIN; {}; PRAGMA user_version = {}; COMMIT;",
                                    kMigrations[size_t(i)], i + 1);
      if (auto ok = db_.exec(sql); !ok) {
        (void)db_.exec("ROLLBACK");
        return fail(Errc::Io, fmt::format("migration to schema {}: {}", i + 1, ok.error().message));
      }
    }
    return {};
  }

  // Runs `write` with synchronous=FULL (the commit fsyncs the WAL, and so everything before it).
  template <class F>
  auto durably(F write) -> decltype(write()) {
    if (auto ok = db_.exec("PRAGMA synchronous = FULL"); !ok) return std::unexpected(ok.error());
    auto result = write();
    (void)db_.exec("PRAGMA synchronous = NORMAL");
    return result;
  }

  Result<void> save_task(const TaskRecord& r, TimePoint now, Sync sync) override {
    if (sync == Sync::Durable) return durably([&] { return save_task(r, now, Sync::Normal); });
    return transaction([&] { return save_task_now(r, now); });
  }

  // Runs `write` in BEGIN IMMEDIATE ... COMMIT. Whatever fails, the transaction is rolled back:
  // a COMMIT that fails (deferred constraint, busy, I/O) leaves it open otherwise, and the next
  // BEGIN would fail while reads see changes that were never committed.
  template <class F>
  Result<void> transaction(F write) {
    if (auto ok = db_.exec("BEGIN IMMEDIATE"); !ok) return ok;
    Result<void> result = write();
    if (result) result = db_.exec("COMMIT");
    if (!result && !sqlite3_get_autocommit(db_.handle())) (void)db_.exec("ROLLBACK");
    return result;
  }

  Result<void> save_task_now(const TaskRecord& r, TimePoint now) {
    Statement prev = db_.prepare("SELECT state, robot FROM tasks WHERE id = ?");
    prev.bind(1, int64_t(r.task.id));
    auto found = prev.step();
    if (!found) return std::unexpected(found.error());
    bool changed = !*found || prev.text(0) != to_string(r.task.state) ||
                   prev.optional(1) != (r.robot ? std::optional<int64_t>(*r.robot) : std::nullopt);
    Statement up = db_.prepare(
        fmt::format("INSERT OR REPLACE INTO tasks({}) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                    kTaskColumns));
    up.bind(1, int64_t(r.task.id))
        .bind(2, int64_t(r.task.zone))
        .bind(3, ms(r.task.deadline))
        .bind(4, int64_t(r.task.priority))
        .bind(5, std::string_view(to_string(r.task.origin)))
        .bind(6, int64_t(r.task.arrival))
        .bind(7, std::string_view(to_string(r.task.state)))
        .bind(8, r.manager)
        .bind(9, r.robot)
        .bind(10, ms(r.submitted))
        .bind(11, opt_ms(r.started))
        .bind(12, opt_ms(r.finished))
        .bind(13, int64_t(r.auctions))
        .bind(14, std::string_view(r.note))
        .bind(15, r.requested)
        .bind(16, int64_t(r.suspensions))
        .bind(17, int64_t(r.swept))
        .bind(18, int64_t(r.task.interruptible ? 1 : 0));
    if (auto ok = up.run(); !ok) return ok;
    if (r.task.origin == TaskOrigin::Allergen) {
      if (auto ok = mark_alerts(r); !ok) return ok;
    }
    if (changed) {
      Statement h =
          db_.prepare("INSERT INTO task_history(task, at_ms, state, robot) VALUES(?,?,?,?)");
      h.bind(1, int64_t(r.task.id))
          .bind(2, ms(now))
          .bind(3, std::string_view(to_string(r.task.state)))
          .bind(4, r.robot);
      if (auto ok = h.run(); !ok) return ok;
    }
    return {};
  }

  // The alerts an allergen task answers learn when it began and when it was done (the first
  // time each; never before the hit).
  Result<void> mark_alerts(const TaskRecord& r) {
    std::optional<int64_t> done =
        r.task.state == TaskState::Done ? opt_ms(r.finished) : std::nullopt;
    if (!r.started && !done) return {};
    Statement s = db_.prepare(
        "UPDATE alerts SET contained_ms = COALESCE(contained_ms, MAX(?1, at_ms)), "
        "cleaned_ms = COALESCE(cleaned_ms, MAX(?2, at_ms)) WHERE task = ?3");
    s.bind(1, opt_ms(r.started)).bind(2, done).bind(3, int64_t(r.task.id));
    return s.run();
  }

  Result<size_t> prune_finished(TimePoint finished_before) override {
    size_t pruned = 0;
    // The newest task stays, whatever its age: max_task_id() must never go down.
    auto ok = transaction([&]() -> Result<void> {
      constexpr const char* kOld =
          "SELECT id FROM tasks WHERE state IN ('done', 'failed', 'cancelled') AND "
          "COALESCE(finished_ms, submitted_ms) < ?1 AND id < (SELECT MAX(id) FROM tasks)";
      for (const char* table : {"task_history", "task_requests"}) {
        Statement h = db_.prepare(fmt::format("DELETE FROM {} WHERE task IN ({})", table, kOld));
        h.bind(1, ms(finished_before));
        if (auto done = h.run(); !done) return done;
      }
      Statement t = db_.prepare(fmt::format("DELETE FROM tasks WHERE id IN ({})", kOld));
      t.bind(1, ms(finished_before));
      if (auto done = t.run(); !done) return done;
      pruned = size_t(sqlite3_changes(db_.handle()));
      return {};
    });
    if (!ok) return std::unexpected(ok.error());
    return pruned;
  }

  Result<std::vector<TaskRecord>> tasks(const TaskFilter& f) override {
    std::string sql = fmt::format("SELECT {} FROM tasks WHERE 1", kTaskColumns);
    if (f.state) sql += " AND state = ?1";
    if (f.zone) sql += " AND zone = ?2";
    if (f.robot) sql += " AND robot = ?3";
    if (f.origin) sql += " AND origin = ?4";
    if (f.unfinished_only) sql += " AND state NOT IN ('done', 'failed', 'cancelled')";
    if (f.submitted_from) sql += " AND submitted_ms >= ?6";
    if (f.submitted_to) sql += " AND submitted_ms < ?7";
    sql += " ORDER BY id DESC LIMIT ?5 OFFSET ?8";
    Statement s = db_.prepare(sql);
    if (f.state) s.bind(1, std::string_view(to_string(*f.state)));
    if (f.zone) s.bind(2, int64_t(*f.zone));
    if (f.robot) s.bind(3, int64_t(*f.robot));
    if (f.origin) s.bind(4, std::string_view(to_string(*f.origin)));
    s.bind(5, int64_t(f.limit));
    if (f.submitted_from) s.bind(6, ms(*f.submitted_from));
    if (f.submitted_to) s.bind(7, ms(*f.submitted_to));
    s.bind(8, int64_t(f.offset));
    std::vector<TaskRecord> out;
    if (auto ok = s.each_row([&](Statement& r) { out.push_back(read_task(r)); }); !ok) {
      return std::unexpected(ok.error());
    }
    std::reverse(out.begin(), out.end());
    return out;
  }

  Result<std::optional<TaskRecord>> task(TaskId id) override {
    Statement s = db_.prepare(fmt::format("SELECT {} FROM tasks WHERE id = ?", kTaskColumns));
    s.bind(1, int64_t(id));
    auto row = s.step();
    if (!row) return std::unexpected(row.error());
    if (!*row) return std::optional<TaskRecord>();
    return std::optional<TaskRecord>(read_task(s));
  }

  Result<std::vector<TaskHistoryEntry>> history(TaskId id) override {
    Statement s =
        db_.prepare("SELECT at_ms, state, robot FROM task_history WHERE task = ? ORDER BY id");
    s.bind(1, int64_t(id));
    std::vector<TaskHistoryEntry> out;
    auto ok = s.each_row([&](Statement& r) {
      TaskHistoryEntry e{
          at_ms(r.integer(0)), task_state_from_string(r.text(1)).value_or(TaskState::Queued), {}};
      if (auto robot = r.optional(2)) e.robot = RobotId(*robot);
      out.push_back(e);
    });
    if (!ok) return std::unexpected(ok.error());
    return out;
  }

  Result<TaskId> max_task_id() override {
    Statement s = db_.prepare("SELECT COALESCE(MAX(id), 0) FROM tasks");
    auto row = s.step();
    if (!row) return std::unexpected(row.error());
    return TaskId(s.integer(0));
  }

  Result<std::map<TaskState, int64_t>> count_tasks() override {
    Statement s = db_.prepare("SELECT state, COUNT(*) FROM tasks GROUP BY state");
    std::map<TaskState, int64_t> out;
    for (;;) {
      auto row = s.step();
      if (!row) return std::unexpected(row.error());
      if (!*row) return out;
      if (auto state = task_state_from_string(s.text(0))) out[*state] = s.integer(1);
    }
  }

  Result<void> put_zone(const Zone& z) override {
    return durably([&] { return put_zone_now(z); });
  }
  Result<void> remove_zone(ZoneId id) override {
    return durably([&] { return remove_zone_now(id); });
  }
  Result<int64_t> add_alert(const AllergenAlert& a) override {
    return durably([&] { return add_alert_now(a); });
  }
  Result<bool> acknowledge_alert(int64_t id, TimePoint at, const std::string& by,
                                 const std::string& note) override {
    return durably([&] { return acknowledge_now(id, at, by, note); });
  }

  Result<void> mark_out_of_service(const OutOfServiceMark& m) override {
    return durably([&] {
      Statement s =
          db_.prepare("INSERT OR REPLACE INTO out_of_service(robot, by, since_ms) VALUES(?,?,?)");
      s.bind(1, int64_t(m.robot)).bind(2, std::string_view(m.by)).bind(3, ms(m.since));
      return s.run();
    });
  }
  Result<void> clear_out_of_service(RobotId robot) override {
    return durably([&] {
      Statement s = db_.prepare("DELETE FROM out_of_service WHERE robot = ?");
      s.bind(1, int64_t(robot));
      return s.run();
    });
  }
  Result<std::vector<OutOfServiceMark>> out_of_service() override {
    Statement s = db_.prepare("SELECT robot, by, since_ms FROM out_of_service ORDER BY robot");
    std::vector<OutOfServiceMark> out;
    for (;;) {
      auto row = s.step();
      if (!row) return std::unexpected(row.error());
      if (!*row) return out;
      out.push_back({RobotId(s.integer(0)), s.text(1), at_ms(s.integer(2))});
    }
  }

  Result<void> put_zone_now(const Zone& z) {
    Statement s = db_.prepare(
        "INSERT OR REPLACE INTO zones(id, name, aliases, x0, y0, x1, y1, removed) "
        "VALUES(?,?,?,?,?,?,?,0)");
    s.bind(1, int64_t(z.id))
        .bind(2, std::string_view(z.name))
        .bind(3, std::string_view(nlohmann::json(z.aliases).dump()))
        .bind(4, int64_t(z.rect.x0))
        .bind(5, int64_t(z.rect.y0))
        .bind(6, int64_t(z.rect.x1))
        .bind(7, int64_t(z.rect.y1));
    return s.run();
  }

  Result<void> remove_zone_now(ZoneId id) {
    Statement s = db_.prepare(
        "INSERT INTO zones(id, name, aliases, x0, y0, x1, y1, removed) VALUES(?, '', '[]', 0, 0, "
        "0, 0, 1) ON CONFLICT(id) DO UPDATE SET removed = 1");
    s.bind(1, int64_t(id));
    return s.run();
  }

  Result<ZoneChanges> zone_changes() override {
    Statement s =
        db_.prepare("SELECT id, name, aliases, x0, y0, x1, y1, removed FROM zones ORDER BY id");
    ZoneChanges out;
    for (;;) {
      auto row = s.step();
      if (!row) return std::unexpected(row.error());
      if (!*row) return out;
      if (s.integer(7) != 0) {
        out.removed.push_back(s.integer(0));
        continue;
      }
      Zone z;
      z.id = s.integer(0);
      z.name = s.text(1);
      auto aliases = nlohmann::json::parse(s.text(2), nullptr, false);
      if (aliases.is_array()) {
        for (const auto& a : aliases) {
          if (a.is_string()) z.aliases.push_back(a.get<std::string>());
        }
      }
      z.rect = Rect{int32_t(s.integer(3)), int32_t(s.integer(4)), int32_t(s.integer(5)),
                    int32_t(s.integer(6))};
      out.added.push_back(std::move(z));
    }
  }

  Result<int64_t> add_alert_now(const AllergenAlert& a) {
    Statement s = db_.prepare(
        "INSERT INTO alerts(at_ms, sensor, allergen, confidence, robot, zone, task, evidence) "
        "VALUES(?,?,?,?,?,?,?,?)");
    s.bind(1, ms(a.at))
        .bind(2, std::string_view(a.sensor))
        .bind(3, std::string_view(a.allergen))
        .bind(4, a.confidence)
        .bind(5, a.robot)
        .bind(6, a.zone)
        .bind(7, a.task)
        .bind(8, std::string_view(a.evidence));
    if (auto ok = s.run(); !ok) return std::unexpected(ok.error());
    int64_t id = sqlite3_last_insert_rowid(db_.handle());
    if (a.task) {
      // A hit on a zone whose task is already under way: contained (and cleaned) by it.
      Statement t = db_.prepare(
          "UPDATE alerts SET contained_ms = (SELECT MAX(t.started_ms, alerts.at_ms) FROM tasks t "
          "WHERE t.id = alerts.task), cleaned_ms = (SELECT MAX(t.finished_ms, alerts.at_ms) FROM "
          "tasks t WHERE t.id = alerts.task AND t.state = 'done') WHERE id = ?");
      t.bind(1, id);
      if (auto ok = t.run(); !ok) return std::unexpected(ok.error());
    }
    return id;
  }

  Result<bool> acknowledge_now(int64_t id, TimePoint at, const std::string& by,
                               const std::string& note) {
    // The first acknowledgement stays: who, when and the note go together.
    Statement s = db_.prepare(
        "UPDATE alerts SET acknowledged_by = CASE WHEN acknowledged_ms IS NULL THEN ?2 ELSE "
        "acknowledged_by END, acknowledged_note = CASE WHEN acknowledged_ms IS NULL THEN ?3 ELSE "
        "acknowledged_note END, acknowledged_ms = COALESCE(acknowledged_ms, ?1) WHERE id = ?4");
    s.bind(1, ms(at)).bind(2, std::string_view(by)).bind(3, std::string_view(note)).bind(4, id);
    if (auto ok = s.run(); !ok) return std::unexpected(ok.error());
    return sqlite3_changes(db_.handle()) > 0;
  }

  static constexpr const char* kAlertColumns =
      "id, at_ms, sensor, allergen, confidence, robot, zone, task, acknowledged_ms, "
      "acknowledged_by, acknowledged_note, evidence != '', contained_ms, cleaned_ms";

  // Reads kAlertColumns, then the evidence in column 14 when @p with_evidence.
  static AllergenAlert read_alert(const Statement& r, bool with_evidence) {
    AllergenAlert a;
    a.id = r.integer(0);
    a.at = at_ms(r.integer(1));
    a.sensor = r.text(2);
    a.allergen = r.text(3);
    a.confidence = r.real(4);
    if (auto v = r.optional(5)) a.robot = RobotId(*v);
    a.zone = r.optional(6);
    a.task = r.optional(7);
    a.acknowledged = opt_tp(r.optional(8));
    a.acknowledged_by = r.text(9);
    a.acknowledged_note = r.text(10);
    a.has_evidence = r.integer(11) != 0;
    a.contained = opt_tp(r.optional(12));
    a.cleaned = opt_tp(r.optional(13));
    if (with_evidence) a.evidence = r.text(14);
    return a;
  }

  Result<std::vector<AllergenAlert>> alerts(bool open_only, size_t limit) override {
    Statement s =
        db_.prepare(fmt::format("SELECT {} FROM alerts {} ORDER BY id DESC LIMIT ?", kAlertColumns,
                                open_only ? "WHERE acknowledged_ms IS NULL" : ""));
    s.bind(1, int64_t(limit));
    std::vector<AllergenAlert> out;
    auto ok = s.each_row([&](Statement& r) { out.push_back(read_alert(r, false)); });
    if (!ok) return std::unexpected(ok.error());
    return out;
  }

  Result<std::optional<AllergenAlert>> alert(int64_t id) override {
    Statement s =
        db_.prepare(fmt::format("SELECT {}, evidence FROM alerts WHERE id = ?", kAlertColumns));
    s.bind(1, id);
    auto row = s.step();
    if (!row) return std::unexpected(row.error());
    if (!*row) return std::optional<AllergenAlert>();
    return std::optional<AllergenAlert>(read_alert(s, true));
  }

  Result<void> save_task_request(TaskId task, const TaskRequestInfo& info) override {
    Statement s = db_.prepare(
        "INSERT OR REPLACE INTO task_requests(task, client, zone_name, x0, y0, x1, y1) "
        "VALUES(?,?,?,?,?,?,?)");
    s.bind(1, int64_t(task)).bind(2, std::string_view(info.client));
    if (info.zone) {
      s.bind(3, std::string_view(info.zone->name))
          .bind(4, int64_t(info.zone->rect.x0))
          .bind(5, int64_t(info.zone->rect.y0))
          .bind(6, int64_t(info.zone->rect.x1))
          .bind(7, int64_t(info.zone->rect.y1));
    } else {
      for (int i = 3; i <= 7; ++i)
        s.bind_null(i);
    }
    return s.run();
  }

  Result<std::vector<RecordTask>> record_tasks(const RecordWindow& w) override {
    Statement s = db_.prepare(fmt::format(
        "SELECT {}, r.client, r.zone_name, r.x0, r.y0, r.x1, r.y1 FROM tasks t LEFT JOIN "
        "task_requests r ON r.task = t.id WHERE t.submitted_ms >= ? AND t.submitted_ms < ? AND "
        "t.id > ? ORDER BY t.id LIMIT ?",
        task_columns_of("t")));
    s.bind(1, ms(w.from)).bind(2, ms(w.to)).bind(3, w.after).bind(4, int64_t(w.limit));
    std::vector<RecordTask> out;
    auto ok = s.each_row([&](Statement& r) {
      RecordTask t{read_task(r), {}};
      constexpr int c = kTaskColumnCount;
      t.request.client = r.text(c);
      if (!r.is_null(c + 1)) {
        t.request.zone = Zone{t.task.task.zone,
                              r.text(c + 1),
                              {},
                              Rect{int32_t(r.integer(c + 2)), int32_t(r.integer(c + 3)),
                                   int32_t(r.integer(c + 4)), int32_t(r.integer(c + 5))}};
      }
      out.push_back(std::move(t));
    });
    if (!ok) return std::unexpected(ok.error());
    return out;
  }

  Result<std::vector<AllergenAlert>> record_alerts(const RecordWindow& w) override {
    Statement s = db_.prepare(fmt::format(
        "SELECT {}, evidence FROM alerts WHERE at_ms >= ? AND at_ms < ? AND id > ? ORDER BY id "
        "LIMIT ?",
        kAlertColumns));
    s.bind(1, ms(w.from)).bind(2, ms(w.to)).bind(3, w.after).bind(4, int64_t(w.limit));
    std::vector<AllergenAlert> out;
    auto ok = s.each_row([&](Statement& r) { out.push_back(read_alert(r, true)); });
    if (!ok) return std::unexpected(ok.error());
    return out;
  }

  Result<void> append_event(TimePoint at, std::string_view kind, std::string_view data) override {
    Statement s = db_.prepare("INSERT INTO events(at_ms, kind, data) VALUES(?,?,?)");
    s.bind(1, ms(at)).bind(2, kind).bind(3, data);
    if (auto ok = s.run(); !ok) return ok;
    // Keep the log bounded; pruning now and then is enough.
    int64_t id = sqlite3_last_insert_rowid(db_.handle());
    if (id % 1000 == 0) {
      Statement prune = db_.prepare("DELETE FROM events WHERE id <= ?");
      prune.bind(1, id - kEventsKept);
      return prune.run();
    }
    return {};
  }

  Result<std::vector<StoredEvent>> events(int64_t after_id, size_t limit) override {
    Statement s =
        db_.prepare("SELECT id, at_ms, kind, data FROM events WHERE id > ? ORDER BY id LIMIT ?");
    s.bind(1, after_id).bind(2, int64_t(limit));
    std::vector<StoredEvent> out;
    auto ok = s.each_row([&](Statement& r) {
      out.push_back({r.integer(0), at_ms(r.integer(1)), r.text(2), r.text(3)});
    });
    if (!ok) return std::unexpected(ok.error());
    return out;
  }

 private:
  Database db_;
};

// What an operator reads when the database is damaged: which file, and what to do about it.
Error corrupt(const std::string& path, const std::string& detail) {
  return Error{Errc::Protocol,
               fmt::format("{}: the database is corrupt ({}). robocleand will not start on it, so "
                           "that nothing more is lost. Stop the service, move {} and its -wal and "
                           "-shm files aside, then restore them from a backup, or try `sqlite3 {} "
                           ".recover | sqlite3 new.db`, or start without it (robocleand creates an "
                           "empty database; stored tasks, zone changes and alerts are then gone)",
                           path, detail, path, path)};
}

// PRAGMA quick_check: every page and index entry well formed (not the slower cross-checks of
// integrity_check); "ok" or up to @p limit problems.
Result<void> quick_check(Database& db, const std::string& path) {
  Statement check = db.prepare("PRAGMA quick_check(5)");
  std::vector<std::string> problems;
  auto ok = check.each_row([&](Statement& row) {
    if (row.text(0) != "ok") problems.push_back(row.text(0));
  });
  if (!ok) {
    if (ok.error().code == Errc::Protocol)
      return std::unexpected(corrupt(path, ok.error().message));
    return fail(ok.error().code, fmt::format("{}: quick_check: {}", path, ok.error().message));
  }
  if (!problems.empty())
    return std::unexpected(corrupt(path, fmt::format("{}", fmt::join(problems, "; "))));
  return {};
}

Result<std::unique_ptr<Store>> open_at(const std::string& path, bool wal,
                                       const StoreOptions& options) {
  auto db = Database::open(path);
  if (!db) return std::unexpected(db.error());
  // A damaged file fails here, before anything is written to it; so does a file that is not a
  // database at all (SQLITE_NOTADB on the first read).
  if (auto ok = quick_check(*db, path); !ok) return std::unexpected(ok.error());
  if (wal) {
    Statement mode = db->prepare("PRAGMA journal_mode = WAL");
    auto row = mode.step();
    if (!row) return std::unexpected(row.error());
    if (mode.text(0) != "wal") {
      return fail(Errc::Io,
                  fmt::format("{}: cannot switch to WAL (journal mode {})", path, mode.text(0)));
    }
  }
  if (auto ok = db->exec("PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON;"); !ok) {
    return std::unexpected(ok.error());
  }
  if (options.max_page_count > 0) {
    if (auto ok = db->exec(fmt::format("PRAGMA max_page_count = {}", options.max_page_count));
        !ok) {
      return std::unexpected(ok.error());
    }
  }
  auto store = std::make_unique<SqliteStore>(std::move(*db));
  if (auto ok = store->migrate(); !ok) {
    return fail(ok.error().code, fmt::format("{}: {}", path, ok.error().message));
  }
  return std::unique_ptr<Store>(std::move(store));
}

}  // namespace

Result<std::unique_ptr<Store>> open_sqlite_store(const std::string& path,
                                                 const StoreOptions& options) {
  return open_at(path, true, options);
}

std::unique_ptr<Store> make_memory_store() {
  auto store = open_at(":memory:", false, {});
  return store ? std::move(*store) : nullptr;
}

}  // namespace roboclean::store
