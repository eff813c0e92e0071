// Instance files (TSPLIB, GTSP-LIB, coverage JSON): files written by hand from the formats' rules
// with their optima worked out by hand in their comments, the layouts and header forms of the
// distributed libraries, and published optima of real TSPLIB instances from benchmarks/instances.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>

#include "scantour/io/instance_io.hpp"
#include "scantour/tour/search.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour {
namespace {

std::string data(const std::string& f) {
  return std::string(SCANTOUR_SOURCE_DIR) + "/tests/data/" + f;
}

std::string bench(const std::string& f) {
  return std::string(SCANTOUR_SOURCE_DIR) + "/benchmarks/instances/" + f;
}

tour::Tour exact(const io::MatrixInstance& in) {
  tour::MatrixOracle oracle(in.cost, in.positions);
  tour::CoverageProblem p{in.visibility, &oracle};
  return tour::exact_dp(p);
}

double optimum(const std::string& file) {
  auto in = io::read_instance(data(file));
  EXPECT_TRUE(in.ok()) << in.status().message();
  if (!in.ok()) return -1;
  tour::MatrixOracle oracle(in->cost, in->positions);
  tour::CoverageProblem p{in->visibility, &oracle};
  const auto dp = tour::exact_dp(p);
  const auto ex = tour::exhaustive(p, {}, StopCondition::after_seconds(10));
  EXPECT_EQ(dp.status, tour::TourStatus::kOptimal);
  EXPECT_NEAR(dp.cost, ex.cost, 1e-9);
  tour::SearchOptions so;
  so.iterations = 50;
  const auto ours = tour::search(p, so, StopCondition::after_seconds(5));
  EXPECT_NEAR(ours.cost, dp.cost, 1e-9) << file;
  return dp.cost;
}

TEST(Instances, HandWrittenOptima) {
  EXPECT_DOUBLE_EQ(optimum("tsplib/square5.tsp"), 44.0);  // EUC_2D rounds 7.07 to 7
  EXPECT_DOUBLE_EQ(optimum("tsplib/four.atsp"), 4.0);
  EXPECT_DOUBLE_EQ(optimum("tsplib/tri.tsp"), 5.0);
  EXPECT_DOUBLE_EQ(optimum("tsplib/att4.tsp"), 128.0);  // ATT: ceil-ish of 31.62 is 32
  EXPECT_DOUBLE_EQ(optimum("tsplib/clusters.gtsp"), 12.0);
  EXPECT_DOUBLE_EQ(optimum("tsplib/distributed/hofmeister.gtsp"), 34.0);  // 1-3-5: 10+10+14
  EXPECT_DOUBLE_EQ(optimum("tsplib/distributed/spaced.tsp"), 12.0);       // 3-4-5 triangle
  EXPECT_DOUBLE_EQ(optimum("tsplib/distributed/coords3d.tsp"), 32.0);     // 3 + 13 + 16
}

TEST(Instances, TsplibDistanceFunctions) {
  auto geo = io::read_instance(data("tsplib/geo3.tsp"));
  ASSERT_TRUE(geo.ok());
  // Munich - Berlin by TSPLIB's GEO formula (deg.min coordinates, RRR = 6378.388 km).
  EXPECT_NEAR(geo->cost[0][1], 505.0, 10.0);
  EXPECT_EQ(geo->cost[0][1], geo->cost[1][0]);
  auto tri = io::read_instance(data("tsplib/tri.tsp"));
  ASSERT_TRUE(tri.ok());
  EXPECT_EQ(tri->cost[2][0], 5.0);  // UPPER_ROW mirrored

  // Hand-computed from TSPLIB 95's definitions (nint(x) = (int)(x + 0.5)).
  const double o[3] = {0, 0, 0}, a[3] = {3.5, 1.2, 12.0}, b[3] = {3.4, 4.6, 0.0};
  EXPECT_EQ(io::tsplib_distance("EUC_2D", o, a), 4.0);   // sqrt(13.69) = 3.70
  EXPECT_EQ(io::tsplib_distance("CEIL_2D", o, b), 6.0);  // sqrt(32.72) = 5.72 up
  EXPECT_EQ(io::tsplib_distance("EUC_2D", o, b), 6.0);
  EXPECT_EQ(io::tsplib_distance("MAN_2D", o, a), 5.0);   // nint(4.7)
  EXPECT_EQ(io::tsplib_distance("MAX_2D", o, a), 4.0);   // max(nint(3.5), nint(1.2))
  EXPECT_EQ(io::tsplib_distance("MAX_2D", o, b), 5.0);   // max(nint(3.4), nint(4.6))
  EXPECT_EQ(io::tsplib_distance("EUC_3D", o, a), 13.0);  // sqrt(157.69) = 12.56
  EXPECT_EQ(io::tsplib_distance("MAN_3D", o, a), 17.0);  // nint(16.7)
  EXPECT_EQ(io::tsplib_distance("MAX_3D", o, a), 12.0);
  const double p[3] = {0, 0, 0}, q[3] = {100, 0, 0};
  EXPECT_EQ(io::tsplib_distance("ATT", p, q), 32.0);  // sqrt(1000) = 31.62 -> 32
  const double r[3] = {0, 0, 0}, s[3] = {30, 40, 0};
  EXPECT_EQ(io::tsplib_distance("ATT", r, s), 16.0);  // sqrt(250) = 15.81 -> nint 16, not below
  EXPECT_EQ(io::tsplib_distance("NOPE", r, s), -1.0);
}

// The same symmetric 4 x 4 matrix in every EDGE_WEIGHT_FORMAT of TSPLIB 95.
TEST(Instances, EveryExplicitLayoutGivesTheSameMatrix) {
  const std::vector<std::vector<double>> want = {
      {0, 1, 2, 3}, {1, 0, 4, 5}, {2, 4, 0, 6}, {3, 5, 6, 0}};
  for (const char* f : {"upper_row", "lower_row", "upper_diag_row", "lower_diag_row", "upper_col",
                        "lower_col", "upper_diag_col", "lower_diag_col", "full_matrix"}) {
    auto in = io::read_instance(data(std::string("tsplib/layouts/") + f + ".tsp"));
    ASSERT_TRUE(in.ok()) << f << ": " << in.status().message();
    EXPECT_EQ(in->cost, want) << f;
    EXPECT_EQ(in->kind, "tsp");
  }
  // Asymmetric, with TSPLIB's "infinite" diagonal: kept as given off the diagonal, 0 on it.
  auto a = io::read_instance(data("tsplib/layouts/asym_full.atsp"));
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->kind, "atsp");
  EXPECT_EQ(a->cost, (std::vector<std::vector<double>>{{0, 1, 20}, {300, 0, 4}, {5, 60, 0}}));
  EXPECT_DOUBLE_EQ(exact(*a).cost, 1 + 4 + 5);
}

TEST(Instances, DistributedHeaderForms) {
  // TYPE with a remark, "GTSP_SET_SECTION:" with a colon, EOF.
  auto h = io::read_instance(data("tsplib/distributed/hofmeister.gtsp"));
  ASSERT_TRUE(h.ok()) << h.status().message();
  EXPECT_EQ(h->kind, "gtsp");
  EXPECT_EQ(h->name, "3tiny6");
  EXPECT_EQ(h->clusters.size(), 3u);
  // TYPE: TSP (M.~Hofmeister) with GTSP_SETS is a GTSP (GLNS's files), UPPER_DIAG_ROW,
  // DISPLAY_DATA_TYPE.
  auto g = io::read_instance(data("tsplib/distributed/glns_style.gtsp"));
  ASSERT_TRUE(g.ok()) << g.status().message();
  EXPECT_EQ(g->kind, "gtsp");
  EXPECT_EQ(g->visibility.num_pois(), 1u);  // the start's cluster is covered by starting there
  // KEY : value with blanks, a second COMMENT, " EOF" indented, text after EOF.
  auto s = io::read_instance(data("tsplib/distributed/spaced.tsp"));
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->name, "spaced");
  EXPECT_EQ(s->kind, "tsp");
  // Windows and old Mac line ends, a UTF-8 byte order mark.
  const std::string lines =
      "NAME: t|TYPE: TSP|DIMENSION: 3|EDGE_WEIGHT_TYPE: EUC_2D|"
      "NODE_COORD_SECTION|1 0 0|2 3 0|3 3 4|EOF|";
  for (const std::string eol : {"\r\n", "\r"}) {
    std::string text = "\xEF\xBB\xBF";
    for (char c : lines) text += c == '|' ? eol : std::string(1, c);
    auto t = io::parse_tsplib(text, "eol.tsp");
    ASSERT_TRUE(t.ok()) << t.status().message();
    EXPECT_EQ(t->cost[1][2], 4.0);
  }
  // No EOF at all, trailing blanks after values.
  auto n = io::read_instance(data("tsplib/distributed/no_eof.atsp"));
  ASSERT_TRUE(n.ok()) << n.status().message();
  EXPECT_EQ(n->cost, (std::vector<std::vector<double>>{{0, 7}, {9, 0}}));
}

// A GTSP instance whose every cluster can be reached is not partial: the start's cluster is
// covered by starting there and is no POI of its own.
TEST(Instances, GtspWithEveryClusterReachableIsNotPartial) {
  for (const char* f : {"tsplib/clusters.gtsp", "tsplib/distributed/hofmeister.gtsp",
                        "tsplib/distributed/glns_style.gtsp"}) {
    auto in = io::read_instance(data(f));
    ASSERT_TRUE(in.ok()) << in.status().message();
    EXPECT_EQ(in->visibility.num_pois(), in->clusters.size() - 1) << f;
    for (std::size_t q = 0; q < in->visibility.num_pois(); ++q)
      EXPECT_FALSE(in->visibility.column(PoiId(q)).empty()) << f << ": POI " << q << " unseen";
    const auto t = exact(*in);
    EXPECT_EQ(t.status, tour::TourStatus::kOptimal) << f << ": " << t.message;
    EXPECT_TRUE(t.unobserved.empty()) << f;
    // Node 0 is in the start's cluster and is the first of start_choices.
    const auto& c = in->clusters;
    EXPECT_TRUE(std::any_of(c.begin(), c.end(), [](const std::vector<int>& k) {
      return std::find(k.begin(), k.end(), 0) != k.end();
    }));
    EXPECT_EQ(in->start_choices.front(), 0);
  }
  // glns_style: from the fixed start (file node 1) the best tour is 1-3-1 = 6; the GTSP optimum
  // 2-3-2 = 4 starts at the other node of the start's cluster (start_choices[1]).
  auto g = io::read_instance(data("tsplib/distributed/glns_style.gtsp"));
  ASSERT_TRUE(g.ok());
  EXPECT_DOUBLE_EQ(exact(*g).cost, 6.0);
  ASSERT_EQ(g->start_choices.size(), 2u);
  EXPECT_EQ(g->file_ids[static_cast<std::size_t>(g->start_choices[1])], 2);
}

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

TEST(Instances, AbsurdOrShortFilesFailBeforeAnyMatrixIsMade) {
  const long before = peak_rss_kib();
  auto huge = io::read_instance(data("tsplib-bad/huge_dimension.tsp"));
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.status().message().find("huge_dimension.tsp:3: DIMENSION 100000 is above the "
                                         "limit of 20000 nodes"),
            std::string::npos)
      << huge.status().message();
  EXPECT_NE(huge.status().message().find("80 GB"), std::string::npos) << huge.status().message();
  // 20000 nodes are allowed, but two coordinates are not 20000: refused before the 3.2 GB
  // matrix would be made (the peak resident size does not grow by anything like it).
  auto shorter = io::read_instance(data("tsplib-bad/short_coords.tsp"));
  ASSERT_FALSE(shorter.ok());
  EXPECT_NE(shorter.status().message().find("short_coords.tsp:7: NODE_COORD_SECTION holds 6 "
                                            "numbers; DIMENSION 20000 needs 60000"),
            std::string::npos)
      << shorter.status().message();
  auto matrix = io::read_instance(data("tsplib-bad/short_explicit.atsp"));
  ASSERT_FALSE(matrix.ok());
  EXPECT_NE(matrix.status().message().find("short_explicit.atsp:7: EDGE_WEIGHT_SECTION holds 3 "
                                           "numbers; FULL_MATRIX of DIMENSION 20000 needs "
                                           "400000000"),
            std::string::npos)
      << matrix.status().message();
  EXPECT_LT(peak_rss_kib() - before, 200L * 1024) << "the reader allocated before checking";
  // A smaller limit is honoured.
  auto small = io::read_instance(bench("tsplib/eil51.tsp"), {.max_nodes = 50});
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.status().message().find("above the limit of 50 nodes"), std::string::npos);
}

TEST(Instances, MalformedFilesAreRejectedWithTheLine) {
  struct Case {
    const char* file;
    const char* expect;
  };
  for (const Case& c : {
           Case{"tsplib-bad/no_dimension.tsp", "no_dimension.tsp: the file has no DIMENSION"},
           Case{"tsplib-bad/short_matrix.atsp", "short_matrix.atsp:9: EDGE_WEIGHT_SECTION holds 8"},
           Case{"tsplib-bad/negative.atsp", "negative.atsp:8: cost -4 is negative"},
           Case{"tsplib-bad/nan.atsp", "nan.atsp:9: 'nan' is not a number"},
           Case{"tsplib-bad/unknown_node.gtsp", "unknown_node.gtsp:12: cluster 2 names node 7"},
           Case{"tsplib-bad/unknown_type.tsp", "unknown_type.tsp:2: TYPE 'SOP' is not"},
           Case{"tsplib-bad/unknown_format.tsp",
                "unknown_format.tsp:5: EDGE_WEIGHT_FORMAT 'TRIANGLE' is not one of"},
           Case{"tsplib-bad/no_colon.tsp", "no_colon.tsp:1: 'NAME att532' is neither"},
           Case{"tsplib-bad/missing_cluster.gtsp",
                "missing_cluster.gtsp:10: GTSP_SET_SECTION lacks cluster 3"},
           Case{"tsplib-bad/node_twice.gtsp", "node_twice.gtsp:12: node 2 is in two clusters"},
           Case{"tsplib-bad/fixed_edges.tsp", "fixed_edges.tsp:10: FIXED_EDGES_SECTION"},
       }) {
    auto r = io::read_instance(data(c.file));
    ASSERT_FALSE(r.ok()) << c.file;
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos) << r.status().message();
  }
}

// Real TSPLIB files as collected in benchmarks/instances, solved exactly: the published optima
// (TSPLIB's solutions list) check the files, the GEO formula and the matrix layouts.
TEST(Instances, PublishedOptimaOfSmallTsplibInstances) {
  struct Case {
    const char* file;
    double opt;
  };
  for (const Case& c : {Case{"tsplib/burma14.tsp", 3323},    // GEO
                        Case{"tsplib/ulysses16.tsp", 6859},  // GEO, " EOF" indented
                        Case{"tsplib/gr17.tsp", 2085},       // LOWER_DIAG_ROW
                        Case{"atsp/br17.atsp", 39}}) {       // FULL_MATRIX, 9999 diagonal
    auto in = io::read_instance(bench(c.file));
    ASSERT_TRUE(in.ok()) << in.status().message();
    const auto t = exact(*in);
    EXPECT_EQ(t.status, tour::TourStatus::kOptimal) << c.file << ": " << t.message;
    EXPECT_DOUBLE_EQ(t.cost, c.opt) << c.file;
  }
}

TEST(Instances, CoverageJson) {
  const std::string text = R"({"format": "scantour-coverage/1", "name": "tiny",
    "nodes": [{"x": 0, "y": 0}, {"x": 3, "y": 0}, {"x": 3, "y": 4}, {"x": 0, "y": 4}],
    "pois": 3, "visibility": [[0], [0, 1], [2]]})";
  auto in = io::parse_coverage_json(text, "tiny.json");
  ASSERT_TRUE(in.ok()) << in.status().message();
  tour::MatrixOracle oracle(in->cost, in->positions);
  tour::CoverageProblem p{in->visibility, &oracle};
  const auto t = tour::exact_dp(p);
  // Node 2 (3, 4) covers POIs 0 and 1, node 3 (0, 4) covers POI 2: 0 -> 2 -> 3 -> 0 is
  // 5 + 3 + 4 = 12 (either direction).
  EXPECT_NEAR(t.cost, 12.0, 1e-9);
  EXPECT_EQ(t.nodes.size(), 2u);
  auto bad = io::parse_coverage_json(
      R"({"format": "scantour-coverage/1", "nodes": [{"x":0,"y":0},{"x":1,"y":0}],
    "pois": 1, "visibility": [[4]]})",
      "bad.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("names POI 4"), std::string::npos);
}

// Coverage JSON: every count is checked, against the limits and against the arrays the file
// holds, before anything of its size is made.
TEST(Instances, CoverageJsonCountsAreCheckedBeforeAllocating) {
  auto json = [](const std::string& pois, const std::string& extra = "") {
    return R"({"format": "scantour-coverage/1", "nodes": [{"x":0,"y":0},{"x":1,"y":0}], "pois": )" +
           pois + R"(, "visibility": [[0]])" + extra + "}";
  };
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {json("-1"), "pois must be a whole number from 0 to 1000000 (got -1)"},
      {json("1e13"), "pois must be a whole number"},
      {json("1.5"), "pois must be a whole number"},
      {json("\"3\""), "pois must be a whole number"},
      {json("1000001"), "pois must be a whole number from 0 to 1000000"},
      {json("1", R"(, "costs": [[0, 1]])"), "costs must be an 2 x 2 matrix"},
      {json("1", R"(, "costs": [[0, 1], [1]])"), "costs[1] must hold 2 numbers"},
      {json("1", R"(, "costs": [[0, "a"], [1, 0]])"), "costs[0][1] must be a number"},
      {R"({"format": "scantour-coverage/1", "nodes": [{"x":0,"y":0},{"x":1,"y":0}],
          "pois": 2, "visibility": [[1.5]]})",
       "visibility[0] names POI 1.5"},
      {R"({"format": "scantour-coverage/1", "nodes": [{"x":0,"y":0},{"x":1,"y":0}],
          "pois": 2, "visibility": [[0], [1]]})",
       "visibility must list, for each of the 1 candidates"},
      {R"({"format": "scantour-coverage/1", "nodes": [{"x":0,"y":0},{"y":0}],
          "pois": 1, "visibility": [[0]]})",
       "nodes[1] must be an object with numbers x and y"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    auto in = io::parse_coverage_json(c.text, "c.json");
    ASSERT_FALSE(in.ok());
    EXPECT_NE(in.status().message().find("c.json: " + c.expect), std::string::npos)
        << in.status().message();
  }
  // The node limit is InstanceReadOptions::max_nodes, as for TSPLIB.
  io::InstanceReadOptions small;
  small.max_nodes = 1;
  auto three = io::parse_coverage_json(
      R"({"format": "scantour-coverage/1", "nodes": [{"x":0,"y":0},{"x":1,"y":0},{"x":2,"y":0}],
          "pois": 1, "visibility": [[0], [0]]})",
      "three.json", small);
  ASSERT_FALSE(three.ok());
  EXPECT_NE(three.status().message().find("above the limit of 1 candidates"), std::string::npos)
      << three.status().message();
  // A POI no candidate sees is allowed (the tour is partial).
  auto unseen = io::parse_coverage_json(json("2"), "unseen.json");
  ASSERT_TRUE(unseen.ok()) << unseen.status().message();
  EXPECT_EQ(unseen->visibility.num_pois(), 2u);
}

}  // namespace
}  // namespace scantour
