// What robocleand keeps across restarts: tasks and their history, zones changed at run time,
// allergen alerts and an event log. One real implementation (SQLite) and one in memory for tests.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agents/fleet.hpp"
#include "base/result.hpp"

namespace roboclean::store {

struct AllergenAlert {
  int64_t id = 0;
  TimePoint at{};
  std::string sensor;
  std::string allergen;
  double confidence = 0.0;
  std::optional<RobotId> robot;
  std::optional<ZoneId> zone;
  std::optional<TaskId> task;  // the cleaning task it caused
  std::optional<TimePoint> acknowledged;
  std::string acknowledged_by;
  std::string acknowledged_note;  // what the person who acknowledged it wrote
  // The evidence as JSON: the spectrum that completed the hit and the class limits the
  // classifier applied ("" when the alert has none, e.g. from before schema 3). Only alert()
  // and record_alerts() fill it; alerts() leaves it empty and sets has_evidence.
  std::string evidence;
  bool has_evidence = false;
  // Time to contain: when cleaning of the alert's task began (a robot set off for the zone),
  // and when the zone was done; never before the hit (a later hit on a task under way).
  std::optional<TimePoint> contained;
  std::optional<TimePoint> cleaned;
};

// Who asked for a task and the zone as it was then, for the hygiene record (schema 3).
struct TaskRequestInfo {
  std::string client;        // the API client ("" for schedule and sensor tasks)
  std::optional<Zone> zone;  // the zone when the task was submitted
};

// One task of the hygiene record: the task and, when known, who asked and where.
struct RecordTask {
  TaskRecord task;
  TaskRequestInfo request;
};

// A window of the hygiene record, read a page at a time (keyset: ids above `after`).
struct RecordWindow {
  TimePoint from{};
  TimePoint to{};  // exclusive
  int64_t after = 0;
  size_t limit = 500;
};

struct StoredEvent {
  int64_t id = 0;
  TimePoint at{};
  std::string kind;
  std::string data;  // JSON
};

// A robot an operator took out of service, kept until one returns it (across restarts too).
struct OutOfServiceMark {
  RobotId robot = 0;
  std::string by;  // who took it out, as the command's record names them
  TimePoint since{};
  friend bool operator==(const OutOfServiceMark&, const OutOfServiceMark&) = default;
};

struct TaskFilter {
  std::optional<TaskState> state;
  std::optional<ZoneId> zone;
  std::optional<RobotId> robot;
  std::optional<TaskOrigin> origin;
  bool unfinished_only = false;
  std::optional<TimePoint> submitted_from;  // inclusive
  std::optional<TimePoint> submitted_to;    // exclusive
  size_t limit = 1000;                      // the newest ones ...
  size_t offset = 0;                        // ... after skipping this many newer ones (paging)
};

struct TaskHistoryEntry {
  TimePoint at{};
  TaskState state = TaskState::Queued;
  std::optional<RobotId> robot;
};

struct ZoneChanges {
  std::vector<Zone> added;      // added or replaced through the API
  std::vector<ZoneId> removed;  // removed through the API (also zones of the config)
};

// How far a write must have gone when it returns. Both survive a crash of the process (kill -9);
// Durable also survives a power cut (the WAL is fsynced), and costs an fsync.
enum class Sync : uint8_t { Normal, Durable };

/// Durable state. Every write is committed before it returns, so a caller that acknowledges
/// after a successful write never loses what it acknowledged. Zones and alerts are always
/// written Durable; tasks as the caller says.
class Store {
 public:
  virtual ~Store() = default;

  /// Inserts or updates a task; appends a history entry when its state changed.
  virtual Result<void> save_task(const TaskRecord& task, TimePoint now, Sync sync) = 0;
  /// Tasks matching @p filter, in id order.
  virtual Result<std::vector<TaskRecord>> tasks(const TaskFilter& filter) = 0;
  virtual Result<std::optional<TaskRecord>> task(TaskId id) = 0;
  virtual Result<std::vector<TaskHistoryEntry>> history(TaskId id) = 0;
  /// Deletes finished tasks (done, failed, cancelled) that finished before @p finished_before,
  /// with their history; the newest task always stays, so ids never repeat.
  /// @returns how many were deleted.
  virtual Result<size_t> prune_finished(TimePoint finished_before) = 0;
  /// The largest task id ever stored (0 when none), so ids are never reused.
  virtual Result<TaskId> max_task_id() = 0;
  /// How many stored tasks are in each state (finished ones leave memory; the store counts them).
  virtual Result<std::map<TaskState, int64_t>> count_tasks() = 0;

  virtual Result<void> put_zone(const Zone& zone) = 0;
  virtual Result<void> remove_zone(ZoneId id) = 0;
  virtual Result<ZoneChanges> zone_changes() = 0;

  /// @returns the new alert's id.
  virtual Result<int64_t> add_alert(const AllergenAlert& alert) = 0;
  /// Marks the alert acknowledged by @p by with @p note; the first acknowledgement stays.
  /// @returns false when no alert has that id.
  virtual Result<bool> acknowledge_alert(int64_t id, TimePoint at, const std::string& by,
                                         const std::string& note) = 0;
  /// Newest first, without their evidence (has_evidence says whether there is some).
  virtual Result<std::vector<AllergenAlert>> alerts(bool unacknowledged_only, size_t limit) = 0;
  /// One alert with its evidence.
  virtual Result<std::optional<AllergenAlert>> alert(int64_t id) = 0;

  /// Records who asked for a task and its zone at the time (the hygiene record).
  virtual Result<void> save_task_request(TaskId task, const TaskRequestInfo& info) = 0;
  /// Tasks submitted in [from, to) with an id above `after`, in id order, at most `limit`.
  virtual Result<std::vector<RecordTask>> record_tasks(const RecordWindow& window) = 0;
  /// Alerts raised in [from, to) with an id above `after`, in id order, with their evidence.
  virtual Result<std::vector<AllergenAlert>> record_alerts(const RecordWindow& window) = 0;

  /// Marks a robot out of service (Durable; replaces an earlier mark), or clears its mark.
  virtual Result<void> mark_out_of_service(const OutOfServiceMark& mark) = 0;
  virtual Result<void> clear_out_of_service(RobotId robot) = 0;
  /// The robots marked out of service, in robot order.
  virtual Result<std::vector<OutOfServiceMark>> out_of_service() = 0;

  virtual Result<void> append_event(TimePoint at, std::string_view kind, std::string_view data) = 0;
  /// Events with an id above @p after_id, oldest first.
  virtual Result<std::vector<StoredEvent>> events(int64_t after_id, size_t limit) = 0;
};

struct StoreOptions {
  // A cap on the database size in pages (0: none); tests use it to stand for a full disk.
  int64_t max_page_count = 0;
};

/// Opens (creating and migrating as needed) the SQLite database at @p path, in WAL mode, after
/// PRAGMA quick_check. Fails with Errc::Protocol when the file is corrupt or not a database (the
/// message names the file and what to do; robocleand exits with kExitDataCorrupt).
///
/// Write errors: Errc::Offline when the disk or database is full (the API answers 503 and
/// nothing is changed), Errc::Timeout when locked, Errc::Io otherwise. A failed write leaves no
/// trace: every write is one transaction, rolled back on any failure including COMMIT's.
Result<std::unique_ptr<Store>> open_sqlite_store(const std::string& path,
                                                 const StoreOptions& options = {});
/// A Store that forgets everything at exit, for tests.
std::unique_ptr<Store> make_memory_store();

inline constexpr int kSchemaVersion = 7;

}  // namespace roboclean::store
