#include "scantour/io/instance_io.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

namespace scantour::io {
namespace {

struct Token {
  std::string text;
  int line;
};

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t\r");
  const auto b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

double nint(double x) {
  return std::floor(x + 0.5);
}

double geo_rad(double x) {
  const double pi = 3.141592;
  const double deg = std::trunc(x);
  const double min = x - deg;
  return pi * (deg + 5.0 * min / 3.0) / 180.0;
}

}  // namespace

Result<MatrixInstance> parse_tsplib(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  auto bad = [&](int l, const std::string& what) {
    return Status::Invalid(name + ":" + std::to_string(l) + ": " + what);
  };
  std::map<std::string, std::pair<std::string, int>> spec;  // key -> (value, line)
  std::string section;
  std::vector<Token> coord_tokens, weight_tokens, set_tokens;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t == "EOF") break;
    const auto colon = t.find(':');
    std::string head = trim(colon == std::string::npos ? t : t.substr(0, colon));
    if (head == "NODE_COORD_SECTION" || head == "EDGE_WEIGHT_SECTION" ||
        head == "GTSP_SET_SECTION" || head == "DISPLAY_DATA_SECTION" || head == "DEPOT_SECTION" ||
        head == "FIXED_EDGES_SECTION") {
      section = head;
      continue;
    }
    bool is_key = colon != std::string::npos && !head.empty() &&
                  std::isalpha(static_cast<unsigned char>(head[0]));
    if (is_key) {
      spec[head] = {trim(t.substr(colon + 1)), line_no};
      section.clear();
      continue;
    }
    if (section.empty())
      return bad(line_no,
                 "'" + t.substr(0, 40) + "' is neither a KEY: value line nor section data");
    std::istringstream ls(t);
    std::string tok;
    while (ls >> tok) {
      auto& dst = section == "NODE_COORD_SECTION"    ? coord_tokens
                  : section == "EDGE_WEIGHT_SECTION" ? weight_tokens
                  : section == "GTSP_SET_SECTION"    ? set_tokens
                                                     : weight_tokens;
      if (section == "DISPLAY_DATA_SECTION" || section == "DEPOT_SECTION" ||
          section == "FIXED_EDGES_SECTION")
        continue;
      dst.push_back({tok, line_no});
    }
  }
  auto get = [&](const std::string& k) -> std::optional<std::pair<std::string, int>> {
    auto it = spec.find(k);
    if (it == spec.end()) return std::nullopt;
    return it->second;
  };
  const auto type = get("TYPE");
  const std::string kind_raw = type ? type->first : "TSP";
  std::string kind;
  if (kind_raw == "TSP")
    kind = "tsp";
  else if (kind_raw == "ATSP")
    kind = "atsp";
  else if (kind_raw == "GTSP" || kind_raw == "AGTSP")
    kind = "gtsp";
  else
    return bad(type->second, "TYPE '" + kind_raw + "' is not TSP, ATSP, GTSP or AGTSP");
  const auto dim = get("DIMENSION");
  if (!dim) return Status::Invalid(name + ": the file has no DIMENSION line");
  long n = 0;
  try {
    std::size_t used = 0;
    n = std::stol(dim->first, &used);
    if (used != dim->first.size()) throw std::invalid_argument("");
  } catch (...) {
    return bad(dim->second, "DIMENSION '" + dim->first + "' is not an integer");
  }
  if (n < 2 || n > 100000)
    return bad(dim->second, "DIMENSION " + std::to_string(n) + " is outside [2, 100000]");
  const auto ewt = get("EDGE_WEIGHT_TYPE");
  if (!ewt) return Status::Invalid(name + ": the file has no EDGE_WEIGHT_TYPE line");
  const std::string wt = ewt->first;
  const std::size_t N = static_cast<std::size_t>(n);
  std::vector<std::vector<double>> c(N, std::vector<double>(N, 0.0));
  std::vector<Vec2d> pos;
  auto number = [&](const Token& tk, double& out) -> Status {
    std::istringstream s(tk.text);
    s.imbue(std::locale::classic());
    s >> out;
    if (s.fail() || !s.eof()) return bad(tk.line, "'" + tk.text + "' is not a number");
    if (!std::isfinite(out)) return bad(tk.line, "'" + tk.text + "' is not finite");
    return Status::Ok();
  };
  if (wt == "EUC_2D" || wt == "ATT" || wt == "GEO" || wt == "CEIL_2D") {
    if (coord_tokens.size() != 3 * N)
      return Status::Invalid(
          name + ": NODE_COORD_SECTION holds " + std::to_string(coord_tokens.size()) +
          " numbers; DIMENSION " + std::to_string(n) + " needs " + std::to_string(3 * N) +
          (coord_tokens.empty()
               ? ""
               : " (last at line " + std::to_string(coord_tokens.back().line) + ")"));
    pos.resize(N);
    std::vector<char> seen(N, 0);
    for (std::size_t k = 0; k < N; ++k) {
      double id, x, y;
      if (auto s = number(coord_tokens[3 * k], id); !s.ok()) return s;
      if (auto s = number(coord_tokens[3 * k + 1], x); !s.ok()) return s;
      if (auto s = number(coord_tokens[3 * k + 2], y); !s.ok()) return s;
      if (id != std::floor(id) || id < 1 || id > static_cast<double>(n))
        return bad(coord_tokens[3 * k].line, "node number " + coord_tokens[3 * k].text +
                                                 " is outside 1.." + std::to_string(n));
      const auto i = static_cast<std::size_t>(id) - 1;
      if (seen[i])
        return bad(coord_tokens[3 * k].line,
                   "node " + coord_tokens[3 * k].text + " is listed twice");
      seen[i] = 1;
      pos[i] = Vec2d(x, y);
    }
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = 0; j < N; ++j) {
        if (i == j) continue;
        const double dx = pos[i].x() - pos[j].x(), dy = pos[i].y() - pos[j].y();
        if (wt == "EUC_2D") {
          c[i][j] = nint(std::sqrt(dx * dx + dy * dy));
        } else if (wt == "CEIL_2D") {
          c[i][j] = std::ceil(std::sqrt(dx * dx + dy * dy));
        } else if (wt == "ATT") {
          const double r = std::sqrt((dx * dx + dy * dy) / 10.0);
          const double t = nint(r);
          c[i][j] = t < r ? t + 1 : t;
        } else {
          const double lat_i = geo_rad(pos[i].x()), lon_i = geo_rad(pos[i].y());
          const double lat_j = geo_rad(pos[j].x()), lon_j = geo_rad(pos[j].y());
          const double q1 = std::cos(lon_i - lon_j), q2 = std::cos(lat_i - lat_j),
                       q3 = std::cos(lat_i + lat_j);
          c[i][j] =
              std::floor(6378.388 * std::acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) + 1.0);
        }
      }
    if (wt == "GEO") pos.clear();  // latitudes and longitudes: no plane positions
  } else if (wt == "EXPLICIT") {
    const auto fmt = get("EDGE_WEIGHT_FORMAT");
    if (!fmt)
      return Status::Invalid(name + ": EDGE_WEIGHT_TYPE EXPLICIT needs an EDGE_WEIGHT_FORMAT line");
    const std::string f = fmt->first;
    std::vector<std::pair<std::size_t, std::size_t>> cells;
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = 0; j < N; ++j) {
        if (f == "FULL_MATRIX" || (f == "UPPER_ROW" && j > i) || (f == "LOWER_ROW" && j < i) ||
            (f == "UPPER_DIAG_ROW" && j >= i) || (f == "LOWER_DIAG_ROW" && j <= i))
          cells.emplace_back(i, j);
      }
    if (f != "FULL_MATRIX" && f != "UPPER_ROW" && f != "LOWER_ROW" && f != "UPPER_DIAG_ROW" &&
        f != "LOWER_DIAG_ROW")
      return bad(fmt->second, "EDGE_WEIGHT_FORMAT '" + f + "' is not one scantour reads");
    if (weight_tokens.size() != cells.size())
      return Status::Invalid(
          name + ": EDGE_WEIGHT_SECTION holds " + std::to_string(weight_tokens.size()) +
          " numbers; " + f + " of DIMENSION " + std::to_string(n) + " needs " +
          std::to_string(cells.size()) +
          (weight_tokens.empty()
               ? ""
               : " (last at line " + std::to_string(weight_tokens.back().line) + ")"));
    for (std::size_t k = 0; k < cells.size(); ++k) {
      double v;
      if (auto s = number(weight_tokens[k], v); !s.ok()) return s;
      if (v < 0)
        return bad(weight_tokens[k].line, "cost " + weight_tokens[k].text + " is negative");
      const auto [i, j] = cells[k];
      c[i][j] = v;
      if (f != "FULL_MATRIX") c[j][i] = v;
    }
    for (std::size_t i = 0; i < N; ++i) c[i][i] = 0.0;
  } else {
    return bad(ewt->second,
               "EDGE_WEIGHT_TYPE '" + wt + "' is not EUC_2D, CEIL_2D, ATT, GEO or EXPLICIT");
  }

  MatrixInstance inst;
  inst.name = get("NAME") ? get("NAME")->first : name;
  inst.kind = kind;
  std::vector<std::vector<PoiId>> rows(N);  // rows by file node (0-based)
  std::size_t num_pois = 0;
  if (kind == "gtsp") {
    const auto sets = get("GTSP_SETS");
    if (!sets) return Status::Invalid(name + ": a GTSP file needs a GTSP_SETS line");
    long m = 0;
    try {
      m = std::stol(sets->first);
    } catch (...) {
      return bad(sets->second, "GTSP_SETS '" + sets->first + "' is not an integer");
    }
    if (m < 1 || m > n)
      return bad(sets->second, "GTSP_SETS " + std::to_string(m) + " is outside 1..DIMENSION");
    num_pois = static_cast<std::size_t>(m);
    std::size_t k = 0;
    std::vector<char> set_seen(num_pois, 0), node_seen(N, 0);
    while (k < set_tokens.size()) {
      double sid;
      if (auto s = number(set_tokens[k], sid); !s.ok()) return s;
      if (sid != std::floor(sid) || sid < 1 || sid > static_cast<double>(m))
        return bad(set_tokens[k].line,
                   "cluster number " + set_tokens[k].text + " is outside 1.." + std::to_string(m));
      const auto cl = static_cast<std::size_t>(sid) - 1;
      if (set_seen[cl])
        return bad(set_tokens[k].line, "cluster " + set_tokens[k].text + " is listed twice");
      set_seen[cl] = 1;
      ++k;
      bool ended = false;
      while (k < set_tokens.size()) {
        double v;
        if (auto s = number(set_tokens[k], v); !s.ok()) return s;
        ++k;
        if (v == -1) {
          ended = true;
          break;
        }
        if (v != std::floor(v) || v < 1 || v > static_cast<double>(n))
          return bad(set_tokens[k - 1].line,
                     "cluster " + std::to_string(cl + 1) + " names node " + set_tokens[k - 1].text +
                         ", which does not exist (1.." + std::to_string(n) + ")");
        const auto node = static_cast<std::size_t>(v) - 1;
        if (node_seen[node])
          return bad(set_tokens[k - 1].line,
                     "node " + set_tokens[k - 1].text + " is in two clusters");
        node_seen[node] = 1;
        rows[node].push_back(PoiId(cl));
      }
      if (!ended)
        return bad(set_tokens.empty() ? line_no : set_tokens.back().line,
                   "cluster " + std::to_string(cl + 1) + " is not closed by -1");
    }
    for (std::size_t cl = 0; cl < num_pois; ++cl)
      if (!set_seen[cl])
        return Status::Invalid(name + ": GTSP_SET_SECTION lacks cluster " + std::to_string(cl + 1));
    // The start: the first node of the smallest cluster.
    std::vector<std::vector<int>> members(num_pois);
    for (std::size_t v = 0; v < N; ++v)
      for (PoiId q : rows[v]) members[q.index()].push_back(static_cast<int>(v));
    std::size_t smallest = 0;
    for (std::size_t cl = 1; cl < num_pois; ++cl)
      if (members[cl].size() < members[smallest].size()) smallest = cl;
    inst.start_choices = members[smallest];
  } else {
    // Plain TSP: city 1 is the depot; every other city is a POI seen only from itself.
    num_pois = N - 1;
    for (std::size_t v = 1; v < N; ++v) rows[v].push_back(PoiId(v - 1));
    inst.start_choices = {0};
  }
  // Reorder so that the start is node 0.
  const auto s0 = static_cast<std::size_t>(inst.start_choices.front());
  std::vector<std::size_t> order = {s0};
  for (std::size_t v = 0; v < N; ++v)
    if (v != s0) order.push_back(v);
  inst.cost.assign(N, std::vector<double>(N));
  for (std::size_t a = 0; a < N; ++a)
    for (std::size_t b = 0; b < N; ++b) inst.cost[a][b] = c[order[a]][order[b]];
  if (!pos.empty())
    for (std::size_t a = 0; a < N; ++a) inst.positions.push_back(pos[order[a]]);
  std::vector<std::vector<PoiId>> cand_rows;
  for (std::size_t a = 1; a < N; ++a) cand_rows.push_back(rows[order[a]]);
  // In GTSP the start node's own cluster is covered by starting there.
  if (kind == "gtsp") {
    for (auto& r : cand_rows)
      r.erase(std::remove_if(r.begin(), r.end(),
                             [&](PoiId q) {
                               return std::find(rows[s0].begin(), rows[s0].end(), q) !=
                                      rows[s0].end();
                             }),
              r.end());
  }
  inst.visibility = VisibilityMatrix(num_pois, std::move(cand_rows));
  for (std::size_t a = 0; a < N; ++a) inst.file_ids.push_back(static_cast<int>(order[a]) + 1);
  // Keep the full per-node rows for with_start().
  inst.name = inst.name.empty() ? name : inst.name;
  return inst;
}

Result<MatrixInstance> parse_coverage_json(const std::string& text, const std::string& name) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return Status::Invalid(name + ": not valid JSON (" + e.what() + ")");
  }
  try {
    if (j.value("format", "") != "scantour-coverage/1")
      return Status::Invalid(name + ": format must be \"scantour-coverage/1\"");
    const auto& nodes = j.at("nodes");
    if (!nodes.is_array() || nodes.size() < 2)
      return Status::Invalid(name + ": nodes must list the start and at least one candidate");
    MatrixInstance in;
    in.kind = "coverage";
    in.name = j.value("name", name);
    const std::size_t n = nodes.size();
    for (std::size_t k = 0; k < n; ++k) {
      const double x = nodes[k].at("x").get<double>(), y = nodes[k].at("y").get<double>();
      if (!std::isfinite(x) || !std::isfinite(y))
        return Status::Invalid(name + ": nodes[" + std::to_string(k) + "] is not finite");
      in.positions.emplace_back(x, y);
      in.file_ids.push_back(static_cast<int>(k));
    }
    in.cost.assign(n, std::vector<double>(n, 0.0));
    if (j.contains("costs")) {
      const auto& m = j.at("costs");
      if (!m.is_array() || m.size() != n)
        return Status::Invalid(name + ": costs must be an " + std::to_string(n) + " x " +
                               std::to_string(n) + " matrix");
      for (std::size_t a = 0; a < n; ++a) {
        if (!m[a].is_array() || m[a].size() != n)
          return Status::Invalid(name + ": costs[" + std::to_string(a) + "] must hold " +
                                 std::to_string(n) + " numbers");
        for (std::size_t b = 0; b < n; ++b) {
          const double v = m[a][b].is_null() ? INFINITY : m[a][b].get<double>();
          if (std::isnan(v) || v < 0)
            return Status::Invalid(name + ": costs[" + std::to_string(a) + "][" +
                                   std::to_string(b) + "] must be >= 0 (null = no arc)");
          in.cost[a][b] = a == b ? 0.0 : v;
        }
      }
    } else {
      for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = 0; b < n; ++b)
          in.cost[a][b] = (in.positions[a] - in.positions[b]).norm();
    }
    const std::size_t pois = j.at("pois").get<std::size_t>();
    const auto& vis = j.at("visibility");
    if (!vis.is_array() || vis.size() != n - 1)
      return Status::Invalid(name + ": visibility must list, for each of the " +
                             std::to_string(n - 1) + " candidates, the POIs it sees");
    std::vector<std::vector<PoiId>> rows(n - 1);
    for (std::size_t v = 0; v + 1 < n; ++v)
      for (const auto& q : vis[v]) {
        const long id = q.get<long>();
        if (id < 0 || static_cast<std::size_t>(id) >= pois)
          return Status::Invalid(name + ": visibility[" + std::to_string(v) + "] names POI " +
                                 std::to_string(id) + " (there are " + std::to_string(pois) + ")");
        rows[v].push_back(PoiId(static_cast<std::int32_t>(id)));
      }
    in.visibility = VisibilityMatrix(pois, std::move(rows));
    in.start_choices = {0};
    return in;
  } catch (const nlohmann::json::exception& e) {
    return Status::Invalid(name + ": " + e.what());
  }
}

Result<MatrixInstance> read_instance(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Io(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return Status::Invalid(path + ": the file is empty");
  if (text[first] == '{') return parse_coverage_json(text, path);
  return parse_tsplib(text, path);
}

}  // namespace scantour::io
