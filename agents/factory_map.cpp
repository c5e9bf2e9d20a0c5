#include "agents/factory_map.hpp"

#include <fmt/format.h>

#include <charconv>
#include <optional>
#include <vector>

namespace roboclean {
namespace {

struct Line {
  int number = 0;
  std::string_view text;
};

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

// Splits into lines, dropping comments and blank lines but keeping their numbers.
std::vector<Line> content_lines(std::string_view text) {
  std::vector<Line> lines;
  int number = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++number;
    std::string_view line = text.substr(pos, end - pos);
    size_t first = 0;
    while (first < line.size() && is_blank(line[first]))
      ++first;
    if (first < line.size() && line[first] != '#') lines.push_back({number, line});
    if (end == text.size()) break;
    pos = end + 1;
  }
  return lines;
}

struct Token {
  int line = 0;
  int column = 0;
  std::string_view text;
};

class MapParser {
 public:
  MapParser(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  Result<FactoryMap> parse() {
    if (text_.empty()) return error(1, 1, "empty map file");
    lines_ = content_lines(text_);
    if (lines_.empty()) return error(1, 1, "empty map file: no header and no rows");

    auto header = parse_header();
    if (!header) return std::unexpected(header.error());
    auto [width, height, robots, step_ms] = *header;

    std::vector<CellKind> cells;
    cells.reserve(size_t(width * height));
    struct BasePlace {
      int line, column;
    };
    std::vector<BasePlace> base_places;
    int64_t rows = 0;
    for (; next_line_ < lines_.size(); ++next_line_) {
      const Line& line = lines_[next_line_];
      if (rows == height) {
        return error(line.number, first_column(line.text),
                     fmt::format("extra row: the header says {} rows", height));
      }
      int64_t count = 0;
      int last_column = 1;
      for (size_t i = 0; i < line.text.size(); ++i) {
        char c = line.text[i];
        if (is_blank(c)) continue;
        int column = int(i) + 1;
        if (count == width) {
          return error(line.number, column,
                       fmt::format("row {} is longer than the width {}", rows + 1, width));
        }
        switch (c) {
          case 'E':
            cells.push_back(CellKind::Empty);
            break;
          case 'O':
            cells.push_back(CellKind::Obstacle);
            break;
          case 'B':
            cells.push_back(CellKind::Base);
            base_places.push_back({line.number, column});
            break;
          default:
            return error(line.number, column,
                         fmt::format("unknown cell '{}' (expected E, O or B)", printable(c)));
        }
        ++count;
        last_column = column + 1;
      }
      if (count < width) {
        return error(line.number, last_column,
                     fmt::format("row {} has {} cells, expected {}", rows + 1, count, width));
      }
      ++rows;
    }
    if (rows < height) {
      return error(end_line(), 1, fmt::format("expected {} rows, found {}", height, rows));
    }
    if (int64_t(base_places.size()) != robots) {
      return error(robots_token_.line, robots_token_.column,
                   fmt::format("the header says {} robots but the map has {} base cells (B)",
                               robots, base_places.size()));
    }

    FactoryMap map{Grid(int32_t(width), int32_t(height), std::move(cells)), int32_t(robots),
                   int32_t(step_ms)};
    auto walled = first_walled_in_base(map.grid);
    if (walled) {
      const auto& place = base_places[*walled];
      return error(place.line, place.column,
                   fmt::format("the base of robot {} at {} is walled in: no empty cell is "
                               "reachable from it",
                               *walled + 1, to_string(map.grid.bases()[*walled])));
    }
    return map;
  }

 private:
  struct Header {
    int64_t width, height, robots, step_ms;
  };

  static char printable(char c) { return (c >= 0x20 && c < 0x7f) ? c : '?'; }

  static int first_column(std::string_view text) {
    size_t i = 0;
    while (i < text.size() && is_blank(text[i]))
      ++i;
    return int(i) + 1;
  }

  int end_line() const {
    int lines = 1;
    for (char c : text_)
      lines += c == '\n';
    return text_.ends_with('\n') ? lines - 1 : lines;
  }

  // The header is the first four integers; they may share a line or stand one per line.
  Result<Header> parse_header() {
    static constexpr const char* kNames[] = {"width", "height", "robot count", "step_ms"};
    std::vector<Token> tokens;
    int64_t values[4] = {};
    while (tokens.size() < 4) {
      if (next_line_ == lines_.size()) {
        return error(end_line(), 1,
                     fmt::format("missing header: expected 4 integers W H ROBOTS STEP_MS, "
                                 "found {}",
                                 tokens.size()));
      }
      const Line& line = lines_[next_line_];
      size_t i = 0;
      while (i < line.text.size()) {
        if (is_blank(line.text[i])) {
          ++i;
          continue;
        }
        size_t start = i;
        while (i < line.text.size() && !is_blank(line.text[i]))
          ++i;
        Token t{line.number, int(start) + 1, line.text.substr(start, i - start)};
        if (tokens.size() == 4) {
          return error(t.line, t.column, "unexpected text after the 4 header integers");
        }
        size_t k = tokens.size();
        auto [end, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), values[k]);
        if (ec != std::errc{} || end != t.text.data() + t.text.size()) {
          return error(t.line, t.column,
                       fmt::format("missing header: expected the {} as an integer, found '{}'",
                                   kNames[k], t.text.substr(0, 16)));
        }
        tokens.push_back(t);
      }
      ++next_line_;
    }
    Header h{values[0], values[1], values[2], values[3]};
    if (h.width < 1 || h.width > kMaxMapSide) {
      return error(tokens[0].line, tokens[0].column,
                   fmt::format("width {} is out of range 1..{}", h.width, kMaxMapSide));
    }
    if (h.height < 1 || h.height > kMaxMapSide) {
      return error(tokens[1].line, tokens[1].column,
                   fmt::format("height {} is out of range 1..{}", h.height, kMaxMapSide));
    }
    if (h.width * h.height > kMaxMapCells) {
      return error(tokens[0].line, tokens[0].column,
                   fmt::format("map of {}x{} cells is larger than the limit of {} cells", h.width,
                               h.height, kMaxMapCells));
    }
    if (h.robots < 1 || h.robots > kMaxRobots) {
      return error(tokens[2].line, tokens[2].column,
                   fmt::format("robot count {} is out of range 1..{}", h.robots, kMaxRobots));
    }
    if (h.step_ms < 0 || h.step_ms > 3'600'000) {
      return error(tokens[3].line, tokens[3].column,
                   fmt::format("step_ms {} is out of range 0..3600000", h.step_ms));
    }
    robots_token_ = tokens[2];
    return h;
  }

  // A base is walled in when its 4-connected region holds no empty cell.
  static std::optional<size_t> first_walled_in_base(const Grid& grid) {
    std::vector<int32_t> region(grid.cell_count(), -1);
    std::vector<bool> region_has_empty;
    std::vector<size_t> stack;
    for (size_t b = 0; b < grid.bases().size(); ++b) {
      size_t start = grid.index(grid.bases()[b]);
      if (region[start] < 0) {
        int32_t id = int32_t(region_has_empty.size());
        bool has_empty = false;
        region[start] = id;
        stack.push_back(start);
        while (!stack.empty()) {
          Cell c = grid.cell_at(stack.back());
          stack.pop_back();
          has_empty = has_empty || grid.at(c) == CellKind::Empty;
          for (Cell n :
               {Cell{c.x + 1, c.y}, Cell{c.x - 1, c.y}, Cell{c.x, c.y + 1}, Cell{c.x, c.y - 1}}) {
            if (grid.passable(n) && region[grid.index(n)] < 0) {
              region[grid.index(n)] = id;
              stack.push_back(grid.index(n));
            }
          }
        }
        region_has_empty.push_back(has_empty);
      }
      if (!region_has_empty[size_t(region[start])]) return b;
    }
    return std::nullopt;
  }

  std::unexpected<Error> error(int line, int column, const std::string& reason) const {
    return fail(Errc::Invalid, fmt::format("{}:{}:{}: {}", source_, line, column, reason));
  }

  std::string_view text_;
  std::string_view source_;
  std::vector<Line> lines_;
  size_t next_line_ = 0;
  Token robots_token_;
};

}  // namespace

Result<FactoryMap> parse_factory_map(std::string_view text, std::string_view source) {
  return MapParser(text, source).parse();
}

}  // namespace roboclean
