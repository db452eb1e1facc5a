#include "headstart/io/import.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/names.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"

namespace headstart {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// ---- CSV (RFC 4180: commas, double quotes with "" inside, CRLF or LF; as spreadsheets write
// it: a byte-order mark, semicolons or tabs, a separator after the last column) ----

struct Csv {
  std::string file;
  char separator = ',';  ///< as found in the header: ',', ';' (European spreadsheets) or tab
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;  ///< the line each row starts on
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The separator the header line uses: the most frequent of ',', ';' and tab outside quotes
// (',' on a tie, and for a one-column file).
char detectSeparator(const std::string& text) {
  std::size_t i = 0;
  // The header is the first line that is neither blank nor a comment.
  for (;;) {
    const std::size_t end = text.find('\n', i);
    const std::string line = text.substr(i, end == std::string::npos ? end : end - i);
    const auto first = line.find_first_not_of(" \t\r");
    if ((first != std::string::npos && line[first] != '#') || end == std::string::npos) break;
    i = end + 1;
  }
  int comma = 0, semicolon = 0, tab = 0;
  bool quoted = false;
  for (; i < text.size() && (quoted || text[i] != '\n'); ++i) {
    const char c = text[i];
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    comma += c == ',';
    semicolon += c == ';';
    tab += c == '\t';
  }
  if (semicolon > comma && semicolon >= tab) return ';';
  if (tab > comma && tab > semicolon) return '\t';
  return ',';
}

std::string separatorName(char c) {
  return c == ';' ? "semicolons" : c == '\t' ? "tabs" : "commas";
}

// The most rows (after the header) and columns a file may have: checked as it is read, so
// that a table far beyond what headstart can hold is refused with its size before it fills
// memory (a 20,000-row travel matrix is 400 million cells). Files above kMaxCsvBytes are
// refused unread.
struct CsvLimits {
  std::size_t rows = std::numeric_limits<std::size_t>::max();
  std::size_t columns = std::numeric_limits<std::size_t>::max();
  std::string what;  ///< what the limit is, for the message ("tasks", "locations")
};
// A full travel matrix at the size limits (kMaxTasks + kMaxAgents locations, 12 characters
// a cell) is about 430 MB.
constexpr std::uintmax_t kMaxCsvBytes = 1ull << 30;
// Columns of the agents' and tasks' tables: their fields and a duration per agent type.
constexpr std::size_t kMaxCsvColumns = 16 + static_cast<std::size_t>(kMaxAgents);

Csv readCsv(const std::string& path, const CsvLimits& limits = {}) {
  Csv csv;
  csv.file = path;
  {
    std::error_code ec;
    const std::uintmax_t bytes = fs::file_size(path, ec);
    if (!ec && bytes > kMaxCsvBytes)
      throw InputError(fmt::format(
          "{}: {} MB, more than the {} MB a file may have here (the size limits: docs/limits.md)",
          path, bytes >> 20, kMaxCsvBytes >> 20));
  }
  std::string text = readFile(path);
  // Excel's "CSV UTF-8" begins with a byte-order mark: not part of the first column's name.
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  // Every name and id ends up in JSON, which holds UTF-8 only: a file in another encoding is
  // refused here, at its line, not by the JSON library later.
  {
    int line = 1;
    for (std::size_t i = 0; i < text.size();) {
      const auto c = static_cast<unsigned char>(text[i]);
      if (c == '\n') ++line;
      std::size_t n = c < 0x80           ? 1
                      : (c >> 5) == 0x6  ? 2
                      : (c >> 4) == 0xE  ? 3
                      : (c >> 3) == 0x1E ? 4
                                         : 0;
      bool ok = n > 0 && i + n <= text.size() && !(n == 2 && c < 0xC2);
      for (std::size_t k = 1; ok && k < n; ++k)
        ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
      if (ok && n == 3) {
        const auto c1 = static_cast<unsigned char>(text[i + 1]);
        ok = !(c == 0xE0 && c1 < 0xA0) && !(c == 0xED && c1 >= 0xA0);
      }
      if (ok && n == 4) {
        const auto c1 = static_cast<unsigned char>(text[i + 1]);
        ok = c <= 0xF4 && !(c == 0xF0 && c1 < 0x90) && !(c == 0xF4 && c1 >= 0x90);
      }
      if (!ok)
        throw InputError(fmt::format(
            "{}:{}: byte {} (0x{:02X}) is not UTF-8: save the file as UTF-8 (Excel: \"CSV UTF-8\")",
            path, line, i + 1, c));
      i += n;
    }
  }
  // Old Mac files end their lines with CR alone.
  if (text.find('\n') == std::string::npos && text.find('\r') != std::string::npos)
    std::replace(text.begin(), text.end(), '\r', '\n');
  csv.separator = detectSeparator(text);
  // Excel's "sep=;" first line names the separator: it is taken, and the line left blank (so
  // that every line keeps its number).
  if (text.rfind("sep=", 0) == 0 && text.size() > 4 && text[4] != '\n' && text[4] != '\r') {
    const std::size_t end = text.find_first_of("\r\n");
    if (end == 5 || end == std::string::npos) {
      csv.separator = text[4];
      text.erase(0, end == std::string::npos ? text.size() : end);
    }
  }
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, wasQuoted = false;
  int line = 1, recordLine = 1;
  auto endField = [&] {
    record.push_back(wasQuoted ? field : trim(field));
    field.clear();
    wasQuoted = false;
  };
  auto endRecord = [&] {
    endField();
    // A line of separators only (a spreadsheet's empty row) is blank too.
    const bool blank =
        std::all_of(record.begin(), record.end(), [](const std::string& f) { return f.empty(); });
    const bool comment = !record.empty() && !record[0].empty() && record[0][0] == '#';
    if (!blank && !comment) {
      if (csv.header.empty()) {
        if (record.size() - 1 > limits.columns)
          throw InputError(fmt::format(
              "{}:{}: {} columns: over the limit of {} for a table of {} (docs/limits.md)", path,
              recordLine, record.size(), limits.columns, limits.what));
        csv.header = record;
      } else {
        if (csv.rows.size() >= limits.rows)
          throw InputError(fmt::format(
              "{}:{}: more than {} rows: over the limit of {} {} (docs/limits.md); nothing was "
              "read further",
              path, recordLine, limits.rows, limits.rows, limits.what));
        csv.rows.push_back(record);
        csv.lines.push_back(recordLine);
      }
    }
    record.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"' && trim(field).empty()) {
      quoted = wasQuoted = true;
      field.clear();
    } else if (c == csv.separator) {
      endField();
    } else if (c == '\n') {
      if (!field.empty() && field.back() == '\r') field.pop_back();
      endRecord();
      recordLine = ++line;
    } else {
      field += c;
    }
  }
  if (quoted) throw InputError(fmt::format("{}:{}: a quoted field is not closed", path, line));
  if (!field.empty() || !record.empty()) {
    if (!field.empty() && field.back() == '\r') field.pop_back();
    endRecord();
  }
  if (csv.header.empty()) throw InputError(path + ": empty (a header row is needed)");
  // A separator after the last column (spreadsheets write one when a row had a cell beyond
  // it) leaves an empty last column: dropped, in the header and in rows where it is empty.
  while (csv.header.size() > 1 && csv.header.back().empty()) csv.header.pop_back();
  for (auto& row : csv.rows)
    while (row.size() > csv.header.size() && row.back().empty()) row.pop_back();
  std::set<std::string> seen;
  for (const auto& h : csv.header)
    if (!seen.insert(h).second)
      throw InputError(fmt::format("{}:1: column \"{}\" appears twice", path, h));
  for (std::size_t r = 0; r < csv.rows.size(); ++r)
    if (csv.rows[r].size() != csv.header.size())
      throw InputError(fmt::format("{}:{}: {} fields, the header has {} (fields separated by {})",
                                   path, csv.lines[r], csv.rows[r].size(), csv.header.size(),
                                   separatorName(csv.separator)));
  return csv;
}

[[noreturn]] void cellFail(const Csv& c, std::size_t row, int col, const std::string& message) {
  throw InputError(
      fmt::format("{}:{}: column \"{}\": {}", c.file, c.lines[row], c.header[col], message));
}

double cellNumber(const Csv& c, std::size_t row, int col) {
  std::string s = c.rows[row][col];
  // Where the separator is not a comma, a comma is the locale's decimal mark ("1,5").
  if (c.separator != ',' && std::count(s.begin(), s.end(), ',') == 1 &&
      s.find('.') == std::string::npos)
    s[s.find(',')] = '.';
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
    cellFail(c, row, col, fmt::format("\"{}\" is not a number", c.rows[row][col]));
  return v;
}

// How the time cells of a CSV folder read: plain numbers in `unitSeconds`, clock times
// (HH:MM[:SS]) as moments from `origin` (releases, deadlines) or as lengths (durations,
// waits, travel times).
struct TimeCells {
  double unitSeconds = 1.0;
  double origin = 0.0;
  std::string unitName = "s";
  bool clock = false;  ///< some cell was a clock time
};

double cellTime(const Csv& c, std::size_t row, int col, TimeCells& t, bool moment) {
  const std::string& s = c.rows[row][col];
  if (const auto clock = clockSeconds(s)) {
    t.clock = true;
    if (!moment) return *clock;
    if (*clock < t.origin)
      cellFail(
          c, row, col,
          fmt::format("{} is before the time origin {} (--time-origin)", s, clockText(t.origin)));
    return *clock - t.origin;
  }
  if (s.find(':') != std::string::npos)
    cellFail(c, row, col, fmt::format("\"{}\" is not a clock time (HH:MM or HH:MM:SS)", s));
  return cellNumber(c, row, col) * t.unitSeconds;
}

void putTime(json& obj, const char* key, const Csv& c, std::size_t row, int col, TimeCells& t,
             bool moment) {
  if (col >= 0 && !c.rows[row][col].empty()) obj[key] = cellTime(c, row, col, t, moment);
}

// " (did you mean X?)" for a misspelt id, and for one that differs only in case (ids are
// compared exactly).
std::string suggestion(const std::string& word, const std::vector<std::string>& known,
                       const char* what = "ids") {
  auto lower = [](std::string v) {
    std::transform(v.begin(), v.end(), v.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    return v;
  };
  for (const auto& k : known)
    if (lower(k) == lower(word) && k != word)
      return fmt::format(" (did you mean {}? {} are case-sensitive)", k, what);
  return didYouMean(word, known);
}

// The columns a table may have; a column starting with '#' is a comment.
void requireKnownColumns(const Csv& c, const std::vector<std::string>& known,
                         const std::string& prefix = "") {
  for (const auto& h : c.header) {
    if (h.empty() || h[0] == '#') continue;
    if (std::find(known.begin(), known.end(), h) != known.end()) continue;
    if (!prefix.empty() && h.rfind(prefix, 0) == 0 && h.size() > prefix.size()) continue;
    throw InputError(fmt::format(
        "{}:1: unknown column \"{}\" (known: {}{}; a column named #... is ignored)", c.file, h,
        fmt::join(known, ", "), prefix.empty() ? "" : ", " + prefix + "TYPE"));
  }
}

void requireColumn(const Csv& c, const std::string& name) {
  if (c.column(name) < 0)
    throw InputError(fmt::format("{}:1: missing column \"{}\"", c.file, name));
}

// A cell into a JSON member: numbers as numbers, an empty cell leaves it out.
void putNumber(json& obj, const char* key, const Csv& c, std::size_t row, int col) {
  if (col >= 0 && !c.rows[row][col].empty()) obj[key] = cellNumber(c, row, col);
}
void putString(json& obj, const char* key, const Csv& c, std::size_t row, int col) {
  if (col >= 0 && !c.rows[row][col].empty()) obj[key] = c.rows[row][col];
}
// A skills cell ("lift; weld", "lift|weld" or "lift weld") as a list of names.
void putSkills(json& obj, const Csv& c, std::size_t row, int col) {
  if (col < 0 || c.rows[row][col].empty()) return;
  json list = json::array();
  std::string word;
  for (const char ch : c.rows[row][col] + " ") {
    if (ch == ' ' || ch == ';' || ch == '|' || ch == '+') {
      if (!word.empty()) list.push_back(word);
      word.clear();
    } else {
      word += ch;
    }
  }
  obj["skills"] = list;
}
// x and y columns as a [x, y] point, or a location id column.
void putPlace(json& obj, const char* key, const Csv& c, std::size_t row, int xCol, int yCol,
              int idCol) {
  const bool hasX = xCol >= 0 && !c.rows[row][xCol].empty();
  const bool hasY = yCol >= 0 && !c.rows[row][yCol].empty();
  if (hasX != hasY) cellFail(c, row, hasX ? yCol : xCol, "give both x and y, or neither");
  if (hasX) obj[key] = json::array({cellNumber(c, row, xCol), cellNumber(c, row, yCol)});
  if (idCol >= 0 && !c.rows[row][idCol].empty()) {
    if (hasX) cellFail(c, row, idCol, "give a location id or x and y, not both");
    obj[key] = c.rows[row][idCol];
  }
}

json travelMatrix(const Csv& c, std::vector<std::string>& locations, TimeCells& time) {
  std::vector<std::string> ids(c.header.begin() + 1, c.header.end());
  if (ids.empty()) throw InputError(c.file + ":1: no locations in the header");
  if (!locations.empty() && ids != locations)
    throw InputError(c.file + ":1: the locations differ from the other travel files'");
  locations = ids;
  if (c.rows.size() != ids.size())
    throw InputError(fmt::format("{}: {} rows, the header names {} locations", c.file,
                                 c.rows.size(), ids.size()));
  json m = json::array();
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    if (c.rows[r][0] != ids[r])
      cellFail(c, r, 0,
               fmt::format("row {} is \"{}\", the header's location {} is \"{}\"", r + 1,
                           c.rows[r][0], r + 1, ids[r]));
    json row = json::array();
    for (std::size_t k = 1; k < c.header.size(); ++k) {
      if (c.rows[r][k].empty()) {
        row.push_back(nullptr);
        continue;
      }
      const double v = cellTime(c, r, static_cast<int>(k), time, false);
      // The cell itself is named, not what a time out of range would break later.
      if (v < 0 || v > kMaxTimeSeconds)
        cellFail(c, r, static_cast<int>(k),
                 fmt::format("travel time {} s from {} to {} is outside [0, {:g}] s (an empty "
                             "cell: no way between them)",
                             c.rows[r][k], ids[r], ids[k - 1], kMaxTimeSeconds));
      row.push_back(v);
    }
    m.push_back(row);
  }
  return m;
}

// ---- the import document ----

struct Place {
  bool isPoint = false;
  Point point;
  std::string location;
};

Place readPlace(const JsonNode& n) {
  Place p;
  if (n.value().is_string()) {
    p.location = n.string();
    return p;
  }
  if (n.arraySize() != 2) n.fail("expected [x, y] or a location id");
  p.isPoint = true;
  p.point = {n.at(std::size_t{0}).number(), n.at(std::size_t{1}).number()};
  return p;
}

// Positions for pictures and for the search's notion of nearby tasks when only a matrix is
// given: classical multidimensional scaling of the symmetrised matrix (mean over matrices,
// unreachable pairs at the largest finite time), by power iteration, scaled into the site.
std::vector<Point> layoutFromMatrices(const std::vector<std::vector<double>>& seconds, int L,
                                      double width, double height) {
  std::vector<double> d2(static_cast<std::size_t>(L) * L, 0.0);
  double largest = 0.0;
  for (const auto& m : seconds)
    for (double v : m)
      if (std::isfinite(v)) largest = std::max(largest, v);
  for (int a = 0; a < L; ++a)
    for (int b = 0; b < L; ++b) {
      double sum = 0.0;
      for (const auto& m : seconds) {
        const double ab = m[a * L + b], ba = m[b * L + a];
        sum += 0.5 * ((std::isfinite(ab) ? ab : largest) + (std::isfinite(ba) ? ba : largest));
      }
      const double d = a == b ? 0.0 : sum / static_cast<double>(seconds.size());
      d2[a * L + b] = d * d;
    }
  // B = -1/2 J D2 J (double centring).
  std::vector<double> rowMean(L, 0.0);
  double all = 0.0;
  for (int a = 0; a < L; ++a) {
    for (int b = 0; b < L; ++b) rowMean[a] += d2[a * L + b] / L;
    all += rowMean[a] / L;
  }
  std::vector<double> B(d2.size());
  for (int a = 0; a < L; ++a)
    for (int b = 0; b < L; ++b)
      B[a * L + b] = -0.5 * (d2[a * L + b] - rowMean[a] - rowMean[b] + all);
  // The two leading eigenvectors of B, scaled by the square roots of their eigenvalues.
  std::vector<std::vector<double>> coords;
  std::vector<std::vector<double>> found;  // unit eigenvectors, for deflation
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<double> v(L), w(L);
    for (int a = 0; a < L; ++a) v[a] = 1.0 + 0.01 * ((a * 7919 + axis * 104729) % 101);
    double lambda = 0.0;
    for (int it = 0; it < 300; ++it) {
      for (int a = 0; a < L; ++a) {
        double s = 0.0;
        for (int b = 0; b < L; ++b) s += B[a * L + b] * v[b];
        w[a] = s;
      }
      for (const auto& u : found) {
        double dot = 0.0;
        for (int a = 0; a < L; ++a) dot += w[a] * u[a];
        for (int a = 0; a < L; ++a) w[a] -= dot * u[a];
      }
      double norm = 0.0;
      for (double x : w) norm += x * x;
      norm = std::sqrt(norm);
      if (norm < 1e-12) break;
      lambda = norm;
      for (int a = 0; a < L; ++a) v[a] = w[a] / norm;
    }
    found.push_back(v);
    const double scale = std::sqrt(std::max(0.0, lambda));
    for (double& x : v) x *= scale;
    coords.push_back(v);
  }
  const double inf = std::numeric_limits<double>::infinity();
  double minX = inf, maxX = -inf, minY = inf, maxY = -inf;
  for (int a = 0; a < L; ++a) {
    minX = std::min(minX, coords[0][a]), maxX = std::max(maxX, coords[0][a]);
    minY = std::min(minY, coords[1][a]), maxY = std::max(maxY, coords[1][a]);
  }
  // One scale for both axes (distances keep their proportions), centred in the site.
  const double span = std::max({maxX - minX, maxY - minY, 1e-9});
  const double padX = 0.5 * (span - (maxX - minX)), padY = 0.5 * (span - (maxY - minY));
  std::vector<Point> pts(L);
  for (int a = 0; a < L; ++a)
    pts[a] = {0.05 * width + 0.9 * width * (coords[0][a] - minX + padX) / span,
              0.05 * height + 0.9 * height * (coords[1][a] - minY + padY) / span};
  return pts;
}

}  // namespace

namespace {

// A row's deadline clock time earlier than its release's is the next day's: the window runs
// over midnight (23:00 to 01:30). Seconds to add to the deadline's clock time.
double overMidnight(const Csv& tasks, const std::vector<std::string>& row) {
  const int rc = tasks.column("release"), dc = tasks.column("deadline");
  if (rc < 0 || dc < 0) return 0.0;
  const auto rel = clockSeconds(row[static_cast<std::size_t>(rc)]),
             due = clockSeconds(row[static_cast<std::size_t>(dc)]);
  return rel && due && *due < *rel ? 86400.0 : 0.0;
}

// How plain numbers and clock times of the folder's time cells read (--time-unit,
// --time-origin); the origin by default is the earliest clock time among the releases and
// deadlines (a deadline over midnight counted on the next day).
TimeCells timeCells(const Csv& tasks, const ImportOptions& options) {
  TimeCells t;
  t.unitName = enumName(options.timeUnit);
  t.unitSeconds = options.timeUnit == TimeUnit::Hours     ? 3600.0
                  : options.timeUnit == TimeUnit::Minutes ? 60.0
                                                          : 1.0;
  if (!options.timeOrigin.empty()) {
    const auto origin = clockSeconds(options.timeOrigin);
    if (!origin)
      throw InputError(fmt::format("--time-origin: \"{}\" is not a clock time (HH:MM or HH:MM:SS)",
                                   options.timeOrigin));
    t.origin = *origin;
    return t;
  }
  std::optional<double> earliest;
  for (const char* column : {"release", "deadline"}) {
    const int col = tasks.column(column);
    if (col < 0) continue;
    const bool deadline = std::string(column) == "deadline";
    for (const auto& row : tasks.rows)
      if (const auto clock = clockSeconds(row[static_cast<std::size_t>(col)])) {
        const double at = *clock + (deadline ? overMidnight(tasks, row) : 0.0);
        earliest = std::min(earliest.value_or(at), at);
      }
  }
  t.origin = earliest.value_or(0.0);
  return t;
}

// The ids a column of a table names must be among `known` (from `what`): each cell that is
// not is refused at its line, with a suggestion.
void requireKnownIds(const Csv& c, const std::string& column, const std::vector<std::string>& known,
                     const std::string& what) {
  const int col = c.column(column);
  if (col < 0) return;
  const std::set<std::string> ids(known.begin(), known.end());
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    const std::string& id = c.rows[r][static_cast<std::size_t>(col)];
    if (!id.empty() && !ids.count(id))
      cellFail(c, r, col, fmt::format("\"{}\" is not {}{}", id, what, suggestion(id, known)));
  }
}

std::vector<std::string> columnValues(const Csv& c, const std::string& column) {
  std::vector<std::string> out;
  const int col = c.column(column);
  if (col >= 0)
    for (const auto& row : c.rows) out.push_back(row[static_cast<std::size_t>(col)]);
  return out;
}

}  // namespace

nlohmann::json csvFolderToImportDocument(const std::string& dir, const ImportOptions& options) {
  const fs::path root(dir);
  if (!fs::is_directory(root)) throw InputError(dir + ": not a folder");
  json doc = {{"format", kImportFormat}, {"version", kImportFormatVersion}};
  const fs::path agentsPath = root / "agents.csv", tasksPath = root / "tasks.csv";
  // The files import reads; another CSV file is most likely one of them misnamed.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(root)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  for (const auto& p : {agentsPath, tasksPath})
    if (!fs::exists(p))
      throw InputError(p.string() + ": missing (an import folder needs it)" +
                       suggestion(p.filename().string(), names, "file names") +
                       (names.empty()
                            ? std::string("; the folder is empty")
                            : fmt::format("; the folder has {}", fmt::join(names, ", "))));

  const Csv agents = readCsv(agentsPath.string(),
                             {static_cast<std::size_t>(kMaxAgents), kMaxCsvColumns, "agents"});
  requireKnownColumns(agents, {"id", "type", "speed", "radius", "x", "y", "start", "skills"});
  requireColumn(agents, "id");
  json agentList = json::array();
  for (std::size_t r = 0; r < agents.rows.size(); ++r) {
    json a;
    putString(a, "id", agents, r, agents.column("id"));
    if (!a.contains("id")) cellFail(agents, r, agents.column("id"), "empty");
    putString(a, "type", agents, r, agents.column("type"));
    putNumber(a, "speed", agents, r, agents.column("speed"));
    putNumber(a, "radius", agents, r, agents.column("radius"));
    putPlace(a, "start", agents, r, agents.column("x"), agents.column("y"), agents.column("start"));
    putSkills(a, agents, r, agents.column("skills"));
    agentList.push_back(a);
  }
  doc["agents"] = agentList;
  std::vector<std::string> types = columnValues(agents, "type");
  if (agents.column("type") < 0) types = columnValues(agents, "id");  // each its own type

  const Csv tasks =
      readCsv(tasksPath.string(), {static_cast<std::size_t>(kMaxTasks), kMaxCsvColumns, "tasks"});
  requireKnownColumns(tasks,
                      {"id", "release", "deadline", "x", "y", "location", "duration", "skills"},
                      "duration:");
  requireColumn(tasks, "id");
  requireColumn(tasks, "deadline");
  for (const auto& h : tasks.header)
    if (h.rfind("duration:", 0) == 0 &&
        std::find(types.begin(), types.end(), h.substr(9)) == types.end())
      throw InputError(fmt::format("{}:1: column \"{}\": no agent in {} has type \"{}\"{}",
                                   tasks.file, h, agents.file, h.substr(9),
                                   suggestion(h.substr(9), types)));
  TimeCells time = timeCells(tasks, options);
  json taskList = json::array();
  for (std::size_t r = 0; r < tasks.rows.size(); ++r) {
    json t;
    putString(t, "id", tasks, r, tasks.column("id"));
    if (!t.contains("id")) cellFail(tasks, r, tasks.column("id"), "empty");
    putTime(t, "release", tasks, r, tasks.column("release"), time, true);
    if (const double next = overMidnight(tasks, tasks.rows[r]); next > 0) {
      const std::string& due = tasks.rows[r][static_cast<std::size_t>(tasks.column("deadline"))];
      t["deadline"] = *clockSeconds(due) + next - time.origin;
    } else {
      putTime(t, "deadline", tasks, r, tasks.column("deadline"), time, true);
    }
    putPlace(t, "location", tasks, r, tasks.column("x"), tasks.column("y"),
             tasks.column("location"));
    putTime(t, "duration", tasks, r, tasks.column("duration"), time, false);
    json byType = json::object();
    for (std::size_t c = 0; c < tasks.header.size(); ++c) {
      const std::string& h = tasks.header[c];
      if (h.rfind("duration:", 0) != 0) continue;
      const std::string& cell = tasks.rows[r][c];
      byType[h.substr(9)] = cell.empty() || cell == "-"
                                ? json(nullptr)
                                : json(cellTime(tasks, r, static_cast<int>(c), time, false));
    }
    if (!byType.empty()) t["durations"] = byType;
    putSkills(t, tasks, r, tasks.column("skills"));
    taskList.push_back(t);
  }
  doc["tasks"] = taskList;

  json order = json::array();
  std::optional<Csv> orderTable;
  if (fs::exists(root / "order.csv")) {
    orderTable = readCsv((root / "order.csv").string());
    const Csv& oc = *orderTable;
    requireKnownColumns(oc, {"before", "after", "wait"});
    requireColumn(oc, "before");
    requireColumn(oc, "after");
    const std::vector<std::string> taskIds = columnValues(tasks, "id");
    requireKnownIds(oc, "before", taskIds, "a task of " + tasks.file);
    requireKnownIds(oc, "after", taskIds, "a task of " + tasks.file);
    for (std::size_t r = 0; r < oc.rows.size(); ++r) {
      json o;
      putString(o, "before", oc, r, oc.column("before"));
      putString(o, "after", oc, r, oc.column("after"));
      putTime(o, "wait", oc, r, oc.column("wait"), time, false);
      order.push_back(o);
    }
  }
  doc["order"] = order;

  if (fs::exists(root / "site.json"))
    doc["site"] = parseJson(readFile((root / "site.json").string()), (root / "site.json").string());

  std::vector<std::string> locations;
  json byType = json::object();
  json single;
  std::string matrixFile;
  std::vector<std::string> unread;
  for (const auto& e : fs::directory_iterator(root)) {
    const std::string name = e.path().filename().string();
    // One row and one column per location, each an agent's start or a task's place.
    const CsvLimits matrixLimits{static_cast<std::size_t>(kMaxTasks + kMaxAgents),
                                 static_cast<std::size_t>(kMaxTasks + kMaxAgents), "locations"};
    if (name == "travel.csv") {
      single = travelMatrix(readCsv(e.path().string(), matrixLimits), locations, time);
      matrixFile = e.path().string();
    } else if (name.rfind("travel.", 0) == 0 && e.path().extension() == ".csv") {
      const std::string type = name.substr(7, name.size() - 7 - 4);
      byType[type] = travelMatrix(readCsv(e.path().string(), matrixLimits), locations, time);
      matrixFile = e.path().string();
    } else if (name != "agents.csv" && name != "tasks.csv" && name != "order.csv" &&
               name != "site.json") {
      unread.push_back(name);
    }
  }
  std::sort(unread.begin(), unread.end());
  // Nothing in the folder is passed over in silence: each file import does not read is
  // named, with the nearest name it reads.
  if (!unread.empty()) {
    const std::vector<std::string> reads = {"agents.csv", "tasks.csv", "order.csv", "site.json",
                                            "travel.csv"};
    std::vector<std::string> named;
    for (const auto& n : unread) {
      std::string hint = suggestion(n, reads, "file names");
      // A table under another name: its header says which it is.
      if (hint.empty() && fs::path(n).extension() == ".csv") {
        std::ifstream in(root / n);
        std::string header;
        std::getline(in, header);
        const auto has = [&header](const char* word) {
          return header.find(word) != std::string::npos;
        };
        if (has("before") && has("after"))
          hint = " (its columns are order.csv's: rename it order.csv)";
        else if (has("deadline"))
          hint = " (its columns are tasks.csv's)";
        else if (has("id") && (has("speed") || has("type") || has("start")))
          hint = " (its columns are agents.csv's)";
      }
      named.push_back(n + hint);
    }
    doc["not_read"] = named;
  }
  const bool idsUsed = (tasks.column("location") >= 0 || agents.column("start") >= 0);
  if (matrixFile.empty() && idsUsed && !unread.empty())
    throw InputError(fmt::format(
        "{}: not read: import reads agents.csv, tasks.csv, order.csv and a travel-time matrix "
        "named travel.csv (or travel.TYPE.csv, one per agent type); locations are given by id, "
        "so a matrix is needed: rename it travel.csv",
        (root / unread.front()).string()));
  if (!matrixFile.empty()) {
    // Every location id the tables name is one of the matrix's, at its file and line.
    const std::string what = "a location of " + matrixFile;
    requireKnownIds(agents, "start", locations, what);
    requireKnownIds(tasks, "location", locations, what);
    if (tasks.column("location") < 0) requireKnownIds(tasks, "id", locations, what);
  }
  if (time.clock || options.timeUnit != TimeUnit::Seconds)
    doc["time"] = {{"unit", time.unitName}, {"origin", clockText(time.origin)}};
  if (!single.is_null()) doc["travel"] = {{"locations", locations}, {"seconds", single}};
  if (!byType.empty()) doc["travel"] = {{"locations", locations}, {"seconds_by_type", byType}};
  // Where each entry came from, so that errors found in the document name the file and line.
  const auto lines = [](const Csv& c) {
    json out = json::array();
    for (std::size_t r = 0; r < c.rows.size(); ++r)
      out.push_back(fmt::format("{}:{}", c.file, c.lines[r]));
    return out;
  };
  doc["source_lines"] = {{"agents", lines(agents)}, {"tasks", lines(tasks)}};
  if (orderTable) doc["source_lines"]["order"] = lines(*orderTable);
  return doc;
}

namespace {

// The keys each object of an import document may have: another is most likely a misspelt
// one, and is refused rather than dropped.
void requireKnownKeys(const JsonNode& node, const std::vector<std::string>& known) {
  if (!node.value().is_object()) return;
  for (const auto& [key, value] : node.value().items())
    if (std::find(known.begin(), known.end(), key) == known.end())
      node.fail(fmt::format("unknown field \"{}\" (known: {}){}", key, fmt::join(known, ", "),
                            didYouMean(key, known)));
}

// What the import document gives, read once: the instance's agents, tasks and order so far,
// each agent's type and start, each task's place; `matrix` when travel times are given.
struct ImportParts {
  InstanceData d;
  bool matrix = false;
  std::vector<std::string> agentType;
  std::vector<Place> agentStart;
  std::set<std::string> types;
  std::vector<Place> taskPlace;
  std::map<std::string, int> taskIndex;
  std::vector<std::set<std::string>> agentSkills;  ///< each agent's skills (may be none)
};

// Agents and their types.
void readImportAgents(const JsonNode& root, ImportParts& p) {
  const JsonNode agentsNode = root.at("agents");
  for (std::size_t i = 0; i < agentsNode.arraySize(); ++i) {
    const JsonNode a = agentsNode.at(i);
    requireKnownKeys(a, {"id", "type", "speed", "radius", "start", "skills"});
    Agent agent;
    agent.id = a.at("id").string();
    std::set<std::string> skills;
    if (auto sk = a.find("skills"))
      for (std::size_t n = 0; n < sk->arraySize(); ++n) skills.insert(sk->at(n).string());
    p.agentSkills.push_back(std::move(skills));
    p.agentType.push_back(a.has("type") ? a.at("type").string() : agent.id);
    p.types.insert(p.agentType.back());
    agent.speedMps = a.has("speed") ? a.at("speed").number() : 1.0;
    agent.radiusMeters = a.has("radius") ? a.at("radius").number() : (p.matrix ? 0.0 : 0.5);
    if (!a.has("start"))
      a.fail(p.matrix ? "missing \"start\": the travel location the agent starts from"
                      : "missing \"start\": [x, y] where the agent starts");
    p.agentStart.push_back(readPlace(a.at("start")));
    if (p.matrix && p.agentStart.back().isPoint)
      a.at("start").fail("with a travel matrix, give the location id the agent starts from");
    if (!p.matrix && !p.agentStart.back().isPoint)
      a.at("start").fail("without a travel matrix, give [x, y] (a location id needs one)");
    if (p.matrix) agent.speedMps = 1.0;  // travel is given in seconds; speeds are not used
    p.d.agents.push_back(agent);
  }
}

// Tasks: windows, durations by agent type, places.
void readImportTasks(const JsonNode& root, ImportParts& p) {
  const int A = static_cast<int>(p.d.agents.size());
  const JsonNode tasksNode = root.at("tasks");
  for (std::size_t k = 0; k < tasksNode.arraySize(); ++k) {
    const JsonNode t = tasksNode.at(k);
    requireKnownKeys(t,
                     {"id", "release", "deadline", "duration", "durations", "location", "skills"});
    Task task;
    task.id = t.at("id").string();
    p.taskIndex.emplace(task.id, static_cast<int>(k));
    task.releaseSeconds = t.has("release") ? t.at("release").number() : 0.0;
    task.deadlineSeconds = t.at("deadline").number();
    task.durationSeconds.assign(A, kCannotDo);
    const bool one = t.has("duration"), byType = t.has("durations");
    if (one == byType)
      t.fail(
          "give \"duration\" (seconds, every agent) or \"durations\" (seconds by agent "
          "type, null or missing: cannot)");
    if (one) {
      const double v = t.at("duration").number();
      std::fill(task.durationSeconds.begin(), task.durationSeconds.end(), v);
    } else {
      const JsonNode m = t.at("durations");
      m.requireObject();
      for (const auto& [type, value] : m.value().items()) {
        if (!p.types.count(type))
          m.at(type).fail(
              fmt::format("no agent has type \"{}\" (types: {})", type, fmt::join(p.types, ", ")));
        const double v = m.at(type).numberOrNullAsInfinity();
        for (int i = 0; i < A; ++i)
          if (p.agentType[i] == type) task.durationSeconds[i] = v;
      }
    }
    // The skills it needs: an agent without every one of them cannot do it, whatever its
    // type's duration says.
    if (auto sk = t.find("skills")) {
      std::set<std::string> known;
      for (const auto& a : p.agentSkills) known.insert(a.begin(), a.end());
      for (std::size_t n = 0; n < sk->arraySize(); ++n) {
        const std::string skill = sk->at(n).string();
        if (!known.count(skill))
          sk->at(n).fail(
              fmt::format("no agent has skill \"{}\" (skills: {}){}", skill,
                          known.empty() ? std::string("none; give agents a \"skills\" list")
                                        : fmt::format("{}", fmt::join(known, ", ")),
                          didYouMean(skill, std::vector<std::string>(known.begin(), known.end()))));
        for (int i = 0; i < A; ++i)
          if (!p.agentSkills[i].count(skill)) task.durationSeconds[i] = kCannotDo;
      }
    }
    if (t.has("location")) {
      p.taskPlace.push_back(readPlace(t.at("location")));
    } else if (p.matrix) {
      p.taskPlace.push_back({false, {}, task.id});  // the task's own id names its location
    } else {
      t.fail("missing \"location\": [x, y]");
    }
    if (p.matrix && p.taskPlace.back().isPoint)
      t.at("location").fail("with a travel matrix, give a location id");
    if (!p.matrix && !p.taskPlace.back().isPoint)
      t.at("location").fail("without a travel matrix, give [x, y]");
    p.d.tasks.push_back(task);
  }
}

void readImportOrder(const JsonNode& root, ImportParts& p) {
  if (auto orderNode = root.find("order")) {
    for (std::size_t c = 0; c < orderNode->arraySize(); ++c) {
      const JsonNode o = orderNode->at(c);
      requireKnownKeys(o, {"before", "after", "wait"});
      OrderConstraint oc;
      auto task = [&](const char* key) {
        const JsonNode n = o.at(key);
        const auto it = p.taskIndex.find(n.string());
        if (it == p.taskIndex.end()) n.fail(fmt::format("no task \"{}\"", n.string()));
        return it->second;
      };
      oc.before = task("before");
      oc.after = task("after");
      oc.waitSeconds = o.has("wait") ? o.at("wait").number() : 0.0;
      p.d.order.push_back(oc);
    }
  }
}

// Geometry: the site (its size and obstacles, in the instance format's notation), through
// the instance reader (one place checks sites, obstacles, windows and order), then the
// motion planner.
Instance plannedImport(const JsonNode& root, ImportParts& p, const std::string& source,
                       const ImportOptions& options) {
  const int A = static_cast<int>(p.d.agents.size()), T = static_cast<int>(p.d.tasks.size());
  double maxX = 1.0, maxY = 1.0;
  for (const auto& place : p.agentStart)
    maxX = std::max(maxX, place.point.x), maxY = std::max(maxY, place.point.y);
  for (const auto& place : p.taskPlace)
    maxX = std::max(maxX, place.point.x), maxY = std::max(maxY, place.point.y);
  json site = {{"width", std::ceil(maxX * 1.05)}, {"height", std::ceil(maxY * 1.05)}};
  json obstacles = json::array();
  if (auto s = root.find("site")) {
    s->requireObject();
    if (s->has("width")) site["width"] = s->at("width").number();
    if (s->has("height")) site["height"] = s->at("height").number();
    if (s->has("obstacles")) obstacles = s->at("obstacles").value();
  }
  json inst = {{"format", "headstart-instance"},
               {"version", 1},
               {"name", p.d.name},
               {"site", site},
               {"obstacles", obstacles}};
  json agentsJ = json::array(), tasksJ = json::array(), orderJ = json::array();
  for (int i = 0; i < A; ++i)
    agentsJ.push_back({{"id", p.d.agents[i].id},
                       {"start", {p.agentStart[i].point.x, p.agentStart[i].point.y}},
                       {"speed", p.d.agents[i].speedMps},
                       {"radius", p.d.agents[i].radiusMeters}});
  for (int k = 0; k < T; ++k) {
    json durs = json::array();
    for (double v : p.d.tasks[k].durationSeconds)
      durs.push_back(std::isfinite(v) ? json(v) : json(nullptr));
    tasksJ.push_back({{"id", p.d.tasks[k].id},
                      {"location", {p.taskPlace[k].point.x, p.taskPlace[k].point.y}},
                      {"release", p.d.tasks[k].releaseSeconds},
                      {"deadline", p.d.tasks[k].deadlineSeconds},
                      {"durations", durs}});
  }
  for (const auto& o : p.d.order)
    orderJ.push_back({{"before", p.d.tasks[o.before].id},
                      {"after", p.d.tasks[o.after].id},
                      {"wait", o.waitSeconds}});
  inst["agents"] = agentsJ;
  inst["tasks"] = tasksJ;
  inst["order"] = orderJ;
  inst["provenance"] = provenanceToJson(p.d.provenance);
  const Instance bare = instanceFromJson(inst, source);
  return planInstance(bare, options.planner);
}

// Closes a matrix of travel times under shortest paths (Floyd-Warshall over its locations):
// where going through another location is quicker than the direct leg (a matrix rounded or
// measured breaks the triangle inequality so), the robot can take that way, and every part of
// headstart that bounds arrivals by the direct leg (bound propagation, the MILP's constants
// and pruning, CP-SAT's model) needs the matrix metric. Returns what it shortened, in words
// (the first few legs and the count), empty when nothing.
std::string closeUnderShortestPaths(std::vector<double>& m, const std::vector<std::string>& names,
                                    const std::string& label) {
  const std::size_t L = names.size();
  const std::vector<double> given = m;
  for (std::size_t c = 0; c < L; ++c) {
    const double* viaRow = m.data() + c * L;
    for (std::size_t a = 0; a < L; ++a) {
      const double toVia = m[a * L + c];
      if (!std::isfinite(toVia)) continue;
      double* row = m.data() + a * L;
      for (std::size_t b = 0; b < L; ++b) row[b] = std::min(row[b], toVia + viaRow[b]);
    }
  }
  std::size_t shortened = 0;
  std::vector<std::string> shown;
  for (std::size_t a = 0; a < L; ++a)
    for (std::size_t b = 0; b < L; ++b) {
      const double was = given[a * L + b], now = m[a * L + b];
      // Below a microsecond (and a part in 10^12) is rounding, not a detour.
      if (!(now < was - std::max(1e-6, 1e-12 * now))) {
        m[a * L + b] = was;
        continue;
      }
      ++shortened;
      if (shown.size() < 5)
        shown.push_back(fmt::format("{} -> {}: {} s by the matrix, {} s through other locations",
                                    names[a], names[b], formatNumber(was), formatNumber(now)));
    }
  if (shortened == 0) return {};
  return fmt::format("{}{} legs shortened to the shortest path through other locations ({}{})",
                     label, shortened, fmt::join(shown, "; "),
                     shortened > shown.size() ? "; ..." : "");
}

// A matrix of the user's: seconds between locations, one for every agent or one per type,
// closed under shortest paths; positions for pictures by multidimensional scaling.
Instance matrixImport(const JsonNode& root, const JsonNode& travelNode, ImportParts& p) {
  requireKnownKeys(travelNode, {"locations", "seconds", "seconds_by_type"});
  const int A = static_cast<int>(p.d.agents.size()), T = static_cast<int>(p.d.tasks.size());
  const JsonNode agentsNode = root.at("agents"), tasksNode = root.at("tasks");
  const JsonNode locNode = travelNode.at("locations");
  std::vector<std::string> locations;
  std::map<std::string, int> locIndex;
  for (std::size_t l = 0; l < locNode.arraySize(); ++l) {
    locations.push_back(locNode.at(l).string());
    if (!locIndex.emplace(locations.back(), static_cast<int>(l)).second)
      locNode.at(l).fail(fmt::format("location \"{}\" appears twice", locations.back()));
  }
  const int L = static_cast<int>(locations.size());
  auto readSeconds = [&](const JsonNode& m) {
    if (static_cast<int>(m.arraySize()) != L)
      m.fail(fmt::format("{} rows, there are {} locations", m.arraySize(), L));
    std::vector<double> out(static_cast<std::size_t>(L) * L);
    for (int a = 0; a < L; ++a) {
      const JsonNode row = m.at(static_cast<std::size_t>(a));
      if (static_cast<int>(row.arraySize()) != L)
        row.fail(fmt::format("{} entries, there are {} locations", row.arraySize(), L));
      for (int b = 0; b < L; ++b) {
        const JsonNode cell = row.at(static_cast<std::size_t>(b));
        const double v = a == b ? 0.0 : cell.numberOrNullAsInfinity();
        if (v < 0) cell.fail(fmt::format("travel time {} is negative", v));
        out[a * L + b] = v;
      }
    }
    return out;
  };
  std::vector<std::vector<double>> matrices;
  std::vector<int> agentMatrix(A, 0);
  const bool hasOne = travelNode.has("seconds"), hasByType = travelNode.has("seconds_by_type");
  if (hasOne == hasByType)
    travelNode.fail("give \"seconds\" (one matrix) or \"seconds_by_type\" (one per agent type)");
  std::vector<std::string> closed;
  if (hasOne) {
    matrices.push_back(readSeconds(travelNode.at("seconds")));
    if (auto c = closeUnderShortestPaths(matrices.back(), locations, ""); !c.empty())
      closed.push_back(std::move(c));
  } else {
    const JsonNode byType = travelNode.at("seconds_by_type");
    byType.requireObject();
    std::map<std::string, int> typeMatrix;
    for (const auto& [type, value] : byType.value().items()) {
      (void)value;
      if (!p.types.count(type)) byType.at(type).fail(fmt::format("no agent has type \"{}\"", type));
      typeMatrix[type] = static_cast<int>(matrices.size());
      matrices.push_back(readSeconds(byType.at(type)));
      if (auto c = closeUnderShortestPaths(matrices.back(), locations,
                                           fmt::format("type \"{}\": ", type));
          !c.empty())
        closed.push_back(std::move(c));
    }
    for (int i = 0; i < A; ++i) {
      const auto it = typeMatrix.find(p.agentType[i]);
      if (it == typeMatrix.end())
        byType.fail(fmt::format("no matrix for agent \"{}\" of type \"{}\"", p.d.agents[i].id,
                                p.agentType[i]));
      agentMatrix[i] = it->second;
    }
  }
  auto locationOf = [&](const Place& place, const JsonNode& where) {
    const auto it = locIndex.find(place.location);
    if (it == locIndex.end())
      where.fail(fmt::format("location \"{}\" is not one of the travel matrix's", place.location));
    return it->second;
  };
  std::vector<int> startLoc(A), taskLoc(T);
  for (int i = 0; i < A; ++i)
    startLoc[i] =
        locationOf(p.agentStart[i], agentsNode.at(static_cast<std::size_t>(i)).at("start"));
  for (int k = 0; k < T; ++k)
    taskLoc[k] = locationOf(p.taskPlace[k], tasksNode.at(static_cast<std::size_t>(k)));

  // Pictures and the search's nearness need positions: scaled multidimensional scaling.
  p.d.siteWidthMeters = p.d.siteHeightMeters = 100.0;
  const std::vector<Point> pos =
      layoutFromMatrices(matrices, L, p.d.siteWidthMeters, p.d.siteHeightMeters);
  for (int i = 0; i < A; ++i) p.d.agents[i].start = pos[startLoc[i]];
  for (int k = 0; k < T; ++k) p.d.tasks[k].location = pos[taskLoc[k]];
  p.d.provenance.layout = "multidimensional scaling of the travel times (for pictures)";

  // One footprint per (matrix, radius): distances are the seconds, speeds are 1.
  TravelData tr;
  tr.planner = "given";
  tr.pathsStored = true;
  std::map<std::pair<int, double>, int> footprintOf;
  for (int i = 0; i < A; ++i) {
    const auto key = std::make_pair(agentMatrix[i], p.d.agents[i].radiusMeters);
    auto [it, added] = footprintOf.emplace(key, static_cast<int>(tr.footprintRadiiMeters.size()));
    if (added) {
      tr.footprintRadiiMeters.push_back(p.d.agents[i].radiusMeters);
      std::vector<double> dist(static_cast<std::size_t>(T) * T);
      const auto& m = matrices[agentMatrix[i]];
      for (int j = 0; j < T; ++j)
        for (int k = 0; k < T; ++k) dist[j * T + k] = j == k ? 0.0 : m[taskLoc[j] * L + taskLoc[k]];
      tr.taskDistanceMeters.push_back(std::move(dist));
    }
    tr.agentFootprint.push_back(it->second);
  }
  tr.startDistanceMeters.resize(static_cast<std::size_t>(A) * T);
  for (int i = 0; i < A; ++i)
    for (int k = 0; k < T; ++k)
      tr.startDistanceMeters[i * T + k] = matrices[agentMatrix[i]][startLoc[i] * L + taskLoc[k]];
  p.d.travel = std::move(tr);
  if (!closed.empty())
    p.d.provenance.travel += fmt::format(", not metric as given: {}", fmt::join(closed, "; "));
  return Instance(std::move(p.d));
}

}  // namespace

namespace {

// Where an error found in a CSV folder's document came from: the file and line of the
// agent, task or order row its path starts with ("tasks[5] ..." -> "tasks.csv:7"); the
// source itself otherwise (a JSON document's errors name its paths).
std::string sourceLineOf(const nlohmann::json& document, const std::string& what,
                         const std::string& source) {
  const auto lines = document.find("source_lines");
  if (lines == document.end() || !lines->is_object()) return source;
  for (const char* table : {"agents", "tasks", "order"}) {
    const std::string prefix = std::string(table) + "[";
    if (what.rfind(prefix, 0) != 0) continue;
    std::size_t n = 0, at = prefix.size();
    while (at < what.size() && std::isdigit(static_cast<unsigned char>(what[at])))
      n = 10 * n + static_cast<std::size_t>(what[at++] - '0');
    const auto rows = lines->find(table);
    if (rows != lines->end() && rows->is_array() && n < rows->size() && (*rows)[n].is_string())
      return (*rows)[n].get<std::string>();
  }
  return source;
}

}  // namespace

Instance importDocument(const nlohmann::json& document, const std::string& source,
                        const ImportOptions& options) {
  try {
    const JsonNode root(document, "");
    root.requireObject();
    if (auto f = root.find("format"); f && f->string() != kImportFormat)
      f->fail(fmt::format("expected \"{}\", got \"{}\"", kImportFormat, f->string()));
    if (auto v = root.find("version"); v && v->integer() != kImportFormatVersion)
      v->fail(fmt::format("version {} is not supported (this build reads {})", v->integer(),
                          kImportFormatVersion));
    requireKnownKeys(root, {"format", "version", "name", "agents", "tasks", "order", "site",
                            "travel", "time", "source_lines", "not_read"});
    const auto travelNode = root.find("travel");
    ImportParts p;
    p.matrix = travelNode.has_value();
    p.d.bestEffort = options.bestEffort;
    p.d.name = !options.name.empty() ? options.name
               : root.has("name")    ? root.at("name").string()
                                     : fs::path(source).stem().string();
    readImportAgents(root, p);
    readImportTasks(root, p);
    readImportOrder(root, p);
    p.d.provenance.importedFrom = fs::path(source).filename().string();
    p.d.provenance.travel = p.matrix ? "given matrix (seconds)" : "planned";
    // The files of a CSV folder that import did not read: said now, and kept in the
    // instance's provenance (`not_read`).
    if (auto unread = root.find("not_read")) {
      std::vector<std::string> names;
      for (std::size_t n = 0; n < unread->arraySize(); ++n) names.push_back(unread->at(n).string());
      if (!names.empty()) {
        spdlog::warn(
            "{}: not read: {} (import reads agents.csv, tasks.csv, order.csv, site.json and "
            "travel.csv or travel.TYPE.csv)",
            source, fmt::join(names, ", "));
        p.d.provenance.other["not_read"] = json(names).dump();
      }
    }
    if (auto time = root.find("time")) {
      // How a CSV folder's times were read: the unit of plain numbers, the clock time that is
      // second 0.
      time->requireObject();
      // Kept as JSON text, as every entry of `other` is (provenanceToJson parses it back).
      p.d.provenance.other["time_unit"] = json(time->at("unit").string()).dump();
      p.d.provenance.other["time_origin"] = json(time->at("origin").string()).dump();
    }
    return p.matrix ? matrixImport(root, *travelNode, p) : plannedImport(root, p, source, options);
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind(source, 0) == 0) throw;
    throw InputError(sourceLineOf(document, what, source) + ": " + what);
  }
}

namespace {

// Plain numbers read as seconds where every duration is under a minute and the windows are
// hours wide: minutes written without --time-unit min, most likely; said, not refused.
void warnIfUnitLooksWrong(const Instance& inst, const std::string& path,
                          const ImportOptions& options) {
  if (options.timeUnit != TimeUnit::Seconds || inst.numTasks() == 0) return;
  double longest = 0.0;
  std::vector<double> windows;
  for (int k = 0; k < inst.numTasks(); ++k) {
    const Task& t = inst.task(k);
    for (double d : t.durationSeconds)
      if (d != kCannotDo) longest = std::max(longest, d);
    windows.push_back(t.deadlineSeconds - t.releaseSeconds);
  }
  std::nth_element(windows.begin(), windows.begin() + windows.size() / 2, windows.end());
  const double median = windows[windows.size() / 2];
  if (longest < 60.0 && median >= 3600.0)
    spdlog::warn(
        "{}: every duration is under a minute (the longest {:.6g} s) while the windows are "
        "hours wide (median {:.1f} h): if the numbers are minutes, import with --time-unit min "
        "(Python: time_unit=\"min\")",
        path, longest, median / 3600);
}

}  // namespace

Instance importInstance(const std::string& path, const ImportOptions& options) {
  if (!fs::is_directory(path))  // a JSON document: its own name, else the file's stem
    return importDocument(parseJson(readFile(path), path), path, options);
  ImportOptions o = options;
  if (o.name.empty()) {  // the folder's name, also when given as "dir/" or "."
    fs::path dir = fs::absolute(path).lexically_normal();
    if (!dir.has_filename()) dir = dir.parent_path();
    o.name = dir.filename().string();
  }
  Instance instance = importDocument(csvFolderToImportDocument(path, o), path, o);
  warnIfUnitLooksWrong(instance, path, o);
  return instance;
}

MomentText importedClockText(const Provenance& provenance) {
  const auto t = importedTime(provenance);
  if (!t || t->originSeconds <= 0) return {};
  const double origin = t->originSeconds;
  return [origin](double seconds) { return clockText(origin + seconds); };
}

TableUnit importedTableUnit(const Provenance& provenance) {
  const auto t = importedTime(provenance);
  switch (t ? t->unit : TimeUnit::Seconds) {
    case TimeUnit::Minutes:
      return {60.0, "min"};
    case TimeUnit::Hours:
      return {3600.0, "h"};
    case TimeUnit::Seconds:
      break;
  }
  return {};
}

}  // namespace headstart
