#include "speech/language/parser.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <initializer_list>

#include "speech/language/spoken_time.hpp"
#include "speech/language/words.hpp"
#include "speech/language/zone_match.hpp"

namespace roboclean::speech {
namespace {

using List = std::initializer_list<std::string_view>;

// Position of the word sequence @p seq in @p w at or after @p from, or npos.
size_t find_seq(const Words& w, List seq, size_t from = 0) {
  if (seq.size() == 0 || w.size() < seq.size()) return std::string::npos;
  for (size_t i = from; i + seq.size() <= w.size(); ++i) {
    size_t k = 0;
    for (auto s : seq) {
      if (w[i + k] != s) break;
      ++k;
    }
    if (k == seq.size()) return i;
  }
  return std::string::npos;
}

// Removes the first occurrence of any of @p seqs; true when one was found.
bool take(Words& w, std::initializer_list<List> seqs) {
  for (auto seq : seqs) {
    if (size_t at = find_seq(w, seq); at != std::string::npos) {
      w.erase(w.begin() + long(at), w.begin() + long(at + seq.size()));
      return true;
    }
  }
  return false;
}

bool has(const Words& w, List words) {
  return std::any_of(w.begin(), w.end(), [&](const std::string& x) {
    return std::find(words.begin(), words.end(), x) != words.end();
  });
}

bool is(const Words& w, std::initializer_list<List> phrases) {
  for (auto p : phrases)
    if (p.size() == w.size() && find_seq(w, p) == 0) return true;
  return false;
}

void strip_politeness(Words& w) {
  // The wake phrase and courtesy at the start, thanks at the end.
  for (bool again = true; again && !w.empty();) {
    again = false;
    for (List lead : {List{"hey"}, List{"robo", "clean"}, List{"roboclean"}, List{"please"},
                      List{"could", "you"}, List{"can", "you"}, List{"would", "you"},
                      List{"will", "you"}, List{"i", "want", "you", "to"},
                      List{"i", "need", "you", "to"}, List{"go", "and"}, List{"kindly"}}) {
      if (find_seq(w, lead) == 0 && w.size() > lead.size()) {
        w.erase(w.begin(), w.begin() + long(lead.size()));
        again = true;
      }
    }
  }
  for (bool again = true; again && w.size() > 1;) {
    again = false;
    for (List tail : {List{"please"}, List{"thanks"}, List{"thank", "you"}, List{"now"}}) {
      if (w.size() > tail.size() &&
          find_seq(w, tail, w.size() - tail.size()) != std::string::npos) {
        w.erase(w.end() - long(tail.size()), w.end());
        again = true;
      }
    }
  }
}

// "robot 2", a robot's name, or the team; removed from @p w.
struct Who {
  std::optional<RobotId> robot;
  bool team = false;
  bool unknown_robot = false;
  int64_t said = 0;
};

Who take_who(Words& w, const ParseContext& ctx) {
  Who who;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    if (w[i] == "robot" && as_number(w[i + 1])) {
      who.said = *as_number(w[i + 1]);
      bool known =
          ctx.robots.empty() || std::any_of(ctx.robots.begin(), ctx.robots.end(),
                                            [&](const RobotName& r) { return r.id == who.said; });
      if (known) who.robot = RobotId(who.said);
      who.unknown_robot = !known;
      size_t from = i;
      if (from > 0 && (w[from - 1] == "with" || w[from - 1] == "using" || w[from - 1] == "for" ||
                       w[from - 1] == "of" || w[from - 1] == "tell"))
        --from;
      w.erase(w.begin() + long(from), w.begin() + long(i + 2));
      return who;
    }
  }
  for (const auto& r : ctx.robots) {
    Words name = to_words(r.name);
    if (name.empty()) continue;
    for (size_t i = 0; i + name.size() <= w.size(); ++i) {
      if (std::equal(name.begin(), name.end(), w.begin() + long(i))) {
        who.robot = r.id;
        w.erase(w.begin() + long(i), w.begin() + long(i + name.size()));
        return who;
      }
    }
  }
  if (take(w, {{"all", "the", "robots"},
               {"all", "robots"},
               {"every", "robot"},
               {"the", "whole", "team"},
               {"whole", "team"},
               {"the", "team"},
               {"the", "robots"},
               {"the", "fleet"},
               {"everyone"},
               {"everybody"},
               {"robots"},
               {"team"},
               {"fleet"},
               {"all"}})) {
    who.team = true;
  }
  return who;
}

// Urgency: "urgently", "priority 3"; removed from @p w. Sets @p bad for a priority out of range.
std::optional<int32_t> take_priority(Words& w, std::string& bad) {
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    if (w[i] == "priority" && as_number(w[i + 1])) {
      int64_t p = *as_number(w[i + 1]);
      size_t from = i > 0 && (w[i - 1] == "with" || w[i - 1] == "at") ? i - 1 : i;
      w.erase(w.begin() + long(from), w.begin() + long(i + 2));
      if (p > 1000) {
        bad = "a priority goes from 0, the most urgent, to 1000";
        return std::nullopt;
      }
      return int32_t(p);
    }
  }
  if (take(w, {{"as", "soon", "as", "possible"},
               {"right", "away"},
               {"straight", "away"},
               {"right", "now"},
               {"with", "high", "priority"},
               {"high", "priority"},
               {"top", "priority"},
               {"urgently"},
               {"urgent"},
               {"asap"},
               {"immediately"},
               {"emergency"}})) {
    take(w, {{"an"}, {"it", "is"}, {"its"}});  // "it's urgent", "an urgent clean"
    return 0;
  }
  if (take(w, {{"with", "low", "priority"}, {"low", "priority"}, {"when", "you", "can"}})) return 5;
  return std::nullopt;
}

Intent of(IntentKind kind, std::vector<ZoneId> zones = {}) {
  Intent i;
  i.kind = kind;
  i.zones = std::move(zones);
  return i;
}

Intent not_understood(std::string reason, std::vector<std::string> suggestions = {}) {
  Intent i;
  i.kind = IntentKind::NotUnderstood;
  i.reason = std::move(reason);
  i.suggestions = std::move(suggestions);
  return i;
}

const std::vector<std::string> kCommandHints = {"clean <zone>", "where is robot <n>",
                                                "pause robot <n>", "what is left to clean"};

// Drops words that say "a task" or "cleaning" around zone names.
void drop_task_words(Words& w) {
  static const std::vector<std::string_view> kWords = {
      "task", "tasks", "job",  "jobs", "cleaning", "clean", "for", "it",    "again",
      "too",  "as",    "well", "me",   "us",       "go",    "now", "number"};
  std::erase_if(w, [](const std::string& x) {
    return std::find(kWords.begin(), kWords.end(), x) != kWords.end();
  });
}

bool only_fillers(const Words& w) {
  return std::all_of(w.begin(), w.end(), [](const std::string& x) { return is_filler(x); });
}

// Zones for a clean, cancel or negated command; NotUnderstood when a piece names none.
std::optional<Intent> zones_of(Words w, const ParseContext& ctx, const ZoneIndex& index,
                               Intent& into) {
  drop_task_words(w);
  if (take(w, {{"right", "here"}, {"here"}, {"where", "i", "am"}, {"around", "me"}})) {
    if (!ctx.here_zone) {
      return not_understood("I do not know where here is: this microphone has no zone",
                            index.closest(w, 3));
    }
    into.zones.push_back(*ctx.here_zone);
    into.here = true;
  }
  if (only_fillers(w)) return std::nullopt;
  ZoneMatches m = index.find(w);
  if (!m.ambiguous.empty()) {
    return not_understood(fmt::format("which zone: {}?", fmt::join(m.ambiguous, " or ")),
                          m.ambiguous);
  }
  if (!m.unmatched.empty()) {
    std::string what = m.unmatched.front();
    if (what.starts_with("zone ")) {
      return not_understood(fmt::format("there is no {}", what), index.closest(w, 3));
    }
    return not_understood(fmt::format("no zone is called \"{}\"", what), index.closest(w, 3));
  }
  for (ZoneId z : m.zones)
    if (std::find(into.zones.begin(), into.zones.end(), z) == into.zones.end())
      into.zones.push_back(z);
  return std::nullopt;
}

std::optional<ControlKind> control_verb(Words& w) {
  if (take(w, {{"send", "home"},
               {"go", "back", "to", "base"},
               {"go", "back", "to", "the", "base"},
               {"go", "home"},
               {"go", "back", "home"},
               {"return", "to", "base"},
               {"return", "to", "the", "base"},
               {"back", "to", "base"},
               {"return", "home"},
               {"come", "home"},
               {"come", "back"},
               {"go", "back"},
               {"dock"},
               {"return"}}))
    return ControlKind::SendHome;
  if (find_seq(w, {"send"}) != std::string::npos && (has(w, {"home", "base", "back"}))) {
    take(w, {{"send"}});
    take(w, {{"to", "the", "base"}, {"to", "base"}, {"home"}, {"back"}, {"base"}});
    return ControlKind::SendHome;
  }
  if (take(w, {{"pause"}, {"hold", "on"}, {"hold"}, {"wait"}})) return ControlKind::Pause;
  if (take(w, {{"resume"},
               {"continue"},
               {"carry", "on"},
               {"unpause"},
               {"start", "again"},
               {"keep", "going"},
               {"go", "on"}}))
    return ControlKind::Resume;
  if (take(w, {{"stop"}, {"halt"}, {"freeze"}})) return ControlKind::Stop;
  return std::nullopt;
}

std::optional<QueryKind> query_kind(const Words& w, bool question) {
  if (has(w, {"battery", "batteries", "charge", "charged", "power"})) return QueryKind::Battery;
  if (has(w, {"alert", "alerts", "allergen", "allergens", "allergy", "allergies"}))
    return QueryKind::Alerts;
  if (has(w, {"left", "remaining", "remain", "remains", "pending", "outstanding", "queue",
              "queued"}) ||
      (question && has(w, {"tasks", "jobs"})))
    return QueryKind::Remaining;
  if (!w.empty() && (w[0] == "where" || w[0] == "wheres")) return QueryKind::Where;
  if (has(w, {"doing", "busy", "working", "up"}) && question) return QueryKind::Doing;
  if (has(w, {"status", "report", "everyone", "everybody"}) || question) return QueryKind::Team;
  return std::nullopt;
}

// "yes", "no", "help": whole answers, not commands.
std::optional<Intent> answer(const Words& w) {
  if (is(w, {{"yes"},
             {"yeah"},
             {"yep"},
             {"yes", "please"},
             {"confirm"},
             {"confirmed"},
             {"do", "it"},
             {"go", "ahead"},
             {"affirmative"},
             {"sure"},
             {"ok"},
             {"okay"},
             {"correct"},
             {"yes", "do", "it"},
             {"yes", "confirm"}}))
    return of(IntentKind::Confirm);
  if (is(w, {{"no"},
             {"nope"},
             {"no", "thanks"},
             {"never", "mind"},
             {"nevermind"},
             {"forget", "it"},
             {"cancel"},
             {"cancel", "that"},
             {"dont"},
             {"do", "not"},
             {"abort"},
             {"negative"},
             {"no", "dont"}}))
    return of(IntentKind::Deny);
  if (is(w, {{"help"}, {"what", "can", "you", "do"}, {"what", "can", "i", "say"}, {"commands"}}))
    return of(IntentKind::Help);
  return std::nullopt;
}

bool asks(const Words& w) {
  return !w.empty() &&
         (w[0] == "where" || w[0] == "wheres" || w[0] == "what" || w[0] == "whats" ||
          w[0] == "how" || w[0] == "hows" || w[0] == "which" || w[0] == "is" || w[0] == "are" ||
          w[0] == "any" || w[0] == "tell" || w[0] == "show" || w[0] == "list" || w[0] == "give" ||
          w[0] == "status" || w[0] == "report" || w[0] == "has" || w[0] == "have");
}

// A question about the fleet: "where is robot 2", "battery", "any alerts".
std::optional<Intent> query(const Words& w, const ParseContext& ctx, Intent out) {
  const bool question = asks(w);
  if (!question && !has(w, {"battery", "status", "alerts", "allergen", "allergens"}))
    return std::nullopt;
  auto q = query_kind(w, question);
  if (!q) return std::nullopt;
  out.kind = IntentKind::Query;
  out.query = *q;
  if (!out.robot && !out.team) {
    const bool about_robots =
        *q == QueryKind::Where || *q == QueryKind::Doing || *q == QueryKind::Battery;
    if (about_robots && ctx.here_robot && has(w, {"you", "your"}))
      out.robot = ctx.here_robot;
    else
      out.team = about_robots || *q == QueryKind::Team;
  }
  if (out.robot) out.team = false;
  return out;
}

// Negation: "don't clean …", "do not …", "never …", "no need to …" (taken off the words).
bool take_negation(Words& w) {
  if (find_seq(w, {"no", "need", "to"}) == 0) {
    w.erase(w.begin(), w.begin() + 3);
    return true;
  }
  if (!w.empty() && (w[0] == "dont" || w[0] == "never" || w[0] == "not")) {
    w.erase(w.begin());
    return true;
  }
  if (find_seq(w, {"do", "not"}) == 0) {
    w.erase(w.begin(), w.begin() + 2);
    return true;
  }
  return false;
}

// Cancelling: "cancel the packing task", "cancel task 12", "call off the oven hall".
std::optional<Intent> cancel(Words& w, bool negated, const ParseContext& ctx,
                             const ZoneIndex& index, Intent out) {
  if (!take(w, {{"cancel"},
                {"call", "off"},
                {"forget", "about"},
                {"forget"},
                {"scrap"},
                {"abort"},
                {"drop"}}))
    return std::nullopt;
  if (negated) return of(IntentKind::Deny);
  out.kind = IntentKind::Cancel;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    if ((w[i] == "task" || w[i] == "number") && as_number(w[i + 1])) {
      out.task = *as_number(w[i + 1]);
      w.erase(w.begin() + long(i), w.begin() + long(i + 2));
      break;
    }
  }
  if (auto fail = zones_of(w, ctx, index, out)) return *fail;
  if (!out.task && out.zones.empty())
    return not_understood("say which zone or task to cancel", index.closest(w, 3));
  out.priority.reset();
  out.deadline.reset();
  return out;
}

// Control: "pause robot 2", "send everyone home", "stop cleaning" (a zone: cancel it).
std::optional<Intent> control(Words& w, bool negated, const ParseContext& ctx,
                              const ZoneIndex& index, Intent out) {
  auto c = control_verb(w);
  if (!c) return std::nullopt;
  Words rest = w;
  drop_task_words(rest);
  if (*c == ControlKind::Stop && !only_fillers(rest)) {
    Intent stop_zone;
    stop_zone.kind = IntentKind::Cancel;
    if (auto fail = zones_of(w, ctx, index, stop_zone)) return *fail;
    if (negated) return of(IntentKind::Negated, stop_zone.zones);
    return stop_zone;
  }
  if (!only_fillers(rest) && !is(rest, {{"you"}, {"yourself"}, {"your", "work"}})) {
    return not_understood(fmt::format("\"{}\" is not a robot or the team", join(rest)),
                          {"robot 1", "all robots"});
  }
  if (negated) return of(IntentKind::Negated);
  out.kind = IntentKind::Control;
  out.control = *c;
  out.priority.reset();
  out.deadline.reset();
  if (!out.robot && !out.team) {
    if (ctx.here_robot)
      out.robot = ctx.here_robot;
    else
      out.team = true;
  }
  return out;
}

// Cleaning: "clean …", "hoover …", or a zone alone ("the oven hall"), "but not …" left out.
Intent clean(Words& w, bool negated, const ParseContext& ctx, const ZoneIndex& index, Intent out) {
  while (take(w, {{"take", "care", "of"},
                  {"clean", "up"},
                  {"tidy", "up"},
                  {"clean"},
                  {"hoover"},
                  {"vacuum"},
                  {"sweep"},
                  {"mop"},
                  {"tidy"},
                  {"scrub"},
                  {"wash"},
                  {"do"},
                  {"send", "to"},
                  {"send"},
                  {"go", "to"},
                  {"have"},
                  {"get"}})) {
  }
  Words except;
  for (List cut : {List{"but", "not"}, List{"except", "for"}, List{"except"}, List{"apart", "from"},
                   List{"but", "leave"}, List{"not"}}) {
    if (size_t at = find_seq(w, cut); at != std::string::npos && at > 0) {
      except.assign(w.begin() + long(at + cut.size()), w.end());
      w.erase(w.begin() + long(at), w.end());
      break;
    }
  }
  out.kind = negated ? IntentKind::Negated : IntentKind::Clean;
  if (auto fail = zones_of(w, ctx, index, out)) return *fail;
  if (!except.empty()) {
    Intent left_out;
    if (auto fail = zones_of(except, ctx, index, left_out)) return *fail;
    std::erase_if(out.zones, [&](ZoneId z) {
      return std::find(left_out.zones.begin(), left_out.zones.end(), z) != left_out.zones.end();
    });
    if (out.zones.empty()) return not_understood("nothing is left to clean in that");
  }
  if (out.zones.empty()) {
    std::vector<std::string> hints = index.closest(w, 3);
    if (hints.empty()) hints = kCommandHints;
    return not_understood("which zone?", hints);
  }
  if (negated) {
    out.priority.reset();
    out.deadline.reset();
    out.robot.reset();
  }
  out.team = false;
  return out;
}

}  // namespace

Intent parse_command(std::string_view text, const ParseContext& ctx) {
  Words w = to_words(text.substr(0, 2000));
  strip_politeness(w);
  if (w.empty() || is(w, {{"robo", "clean"}, {"roboclean"}}))
    return not_understood("say a command after \"robo clean\"", kCommandHints);
  if (auto a = answer(w)) return *a;

  Intent out;
  Who who = take_who(w, ctx);
  if (who.unknown_robot) {
    std::vector<std::string> names;
    for (const auto& r : ctx.robots)
      names.push_back(fmt::format("robot {}", r.id));
    return not_understood(fmt::format("there is no robot {}", who.said), names);
  }
  out.robot = who.robot;
  out.team = who.team;
  if (auto q = query(w, ctx, out)) return *q;

  const bool negated = take_negation(w);
  std::string bad;
  out.priority = take_priority(w, bad);
  if (!bad.empty()) return not_understood(bad);
  out.deadline = take_deadline(w, ctx.now, bad);
  if (!bad.empty()) return not_understood(bad);

  ZoneIndex index(ctx.zones);
  if (auto c = cancel(w, negated, ctx, index, out)) return *c;
  if (auto c = control(w, negated, ctx, index, out)) return *c;
  return clean(w, negated, ctx, index, out);
}

}  // namespace roboclean::speech
