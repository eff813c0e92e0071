#include "scantour/planner/paper_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "scantour/core/text.hpp"
#include "scantour/core/version.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/plots.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/synthetic/scenes.hpp"

namespace scantour::planner {
namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Status run_paper_bench(const PaperBenchOptions& opt) {
  struct Paper {
    const char* scene;
    double ours, truth, minutes_ours, minutes_truth;
    int stops;
  };
  // The paper's Tables 1 and 2 (units as printed; runtimes in minutes).
  const Paper ref[] = {{"cross-room", 47.73, 43.49, 3, 71, 4},
                       {"nine-rooms", 151.67, 151.67, 27, 208 * 60, 6}};
  nlohmann::json out = {{"benchmark", "paper"}, {"version", kVersion}};
  const auto ow = opt.overwrite ? io::Overwrite::kYes : io::Overwrite::kNo;
  if (!opt.out_dir.empty()) {
    if (auto s = io::ensure_directory(opt.out_dir); !s.ok()) return s;
    // Refuse before the work, not after it: every file this run may write.
    std::vector<std::string> targets = {"paper_bench.json"};
    for (const Paper& pr : ref)
      for (const char* suffix : {"-ours.png", "-optimum.png", "-tour-costs.png"})
        targets.push_back(std::string(pr.scene) + suffix);
    for (const auto& t : targets)
      if (auto s = io::check_target(opt.out_dir + "/" + t, std::string(), ow); !s.ok()) return s;
  }
  out["scenes_from"] = opt.datasets_dir.empty() ? "generated in memory" : opt.datasets_dir;
  std::printf("Table 1: tour length (m) and stops\n%-11s | %-18s | %-18s | %-18s | %-22s\n",
              "scene", "ours", "paper's method", "exhaustive optimum", "paper (ours / truth)");
  std::vector<std::string> table2;
  for (const Paper& pr : ref) {
    const std::string scene = pr.scene;
    // The scene: from the folder, or generated (the cloud as the bundled file holds it).
    std::optional<Scenario> sc;
    std::optional<cloud::PointCloud> generated;
    const std::string scan = opt.datasets_dir + "/" + scene + ".ply";
    if (opt.datasets_dir.empty()) {
      auto s = synthetic::scene_by_name(scene);
      if (!s.ok()) return s.status();
      cloud::PointCloud c;
      c.source = scene + ".ply";
      c.format = cloud::Format::kPly;
      c.points = synthetic::sample_surfaces(*s);
      for (const Vec3f& p : c.points) c.bounds.extend(p.cast<double>());
      c.stats.points_read = c.stats.kept = c.points.size();
      generated.emplace(std::move(c));
      sc = s->scenario;
    } else {
      auto r = io::read_scenario(opt.datasets_dir + "/" + scene + ".scenario.yaml");
      if (!r.ok()) return r.status();
      sc = std::move(r).value();
    }
    auto plan_on = [&](Planner& pl) { return generated ? pl.plan(*generated) : pl.plan(scan); };
    PlannerOptions po;
    po.method = PlannerOptions::Method::kOurs;
    Planner ours(*sc, po);
    auto t0 = std::chrono::steady_clock::now();
    auto p_ours = plan_on(ours);
    const double s_ours = since(t0);
    if (!p_ours.ok()) return p_ours.status();
    po.method = PlannerOptions::Method::kPaper;
    Planner paper(*sc, po);
    t0 = std::chrono::steady_clock::now();
    auto p_paper = plan_on(paper);
    const double s_paper = since(t0);
    if (!p_paper.ok()) return p_paper.status();
    // Ground truth on a fresh planner (its own arc cache, so the arc counts stay apart).
    Planner truth(*sc, po);
    auto p_truth0 = plan_on(truth);
    if (!p_truth0.ok()) return p_truth0.status();
    tour::CoverageProblem& prob = *truth.problem();
    t0 = std::chrono::steady_clock::now();
    // From scratch (no incumbent): ours ends with a branch and bound of its own, so the ground
    // truth must not lean on its tour.
    tour::ExhaustiveOptions bnb;
    const tour::Tour best =
        tour::exhaustive(prob, bnb, StopCondition::after_seconds(opt.exhaustive_seconds));
    const double s_truth = since(t0);
    std::vector<double> all;
    std::size_t all_count = 0;
    bool all_done = false;
    if (opt.histogram) {
      tour::ExhaustiveOptions eo;
      eo.branch_and_bound = false;
      eo.on_tour = [&](double cost, const std::vector<int>&) { all.push_back(cost); };
      const tour::Tour full =
          tour::exhaustive(prob, eo, StopCondition::after_seconds(opt.histogram_seconds));
      all_count = full.tours_checked;
      all_done = full.status == tour::TourStatus::kOptimal;
    }
    const tour::Tour best_eval = tour::evaluate(prob, best.nodes);
    std::printf(
        "%-11s | %7.2f m, %d stops | %7.2f m, %d stops | %7.2f m, %zu stops%s | %6.2f / %6.2f, %d "
        "stops\n",
        pr.scene, p_ours->length, static_cast<int>(p_ours->stops.size()), p_paper->length,
        static_cast<int>(p_paper->stops.size()), best_eval.length, best.nodes.size(),
        best.status == tour::TourStatus::kOptimal ? "" : " (not proved)", pr.ours, pr.truth,
        pr.stops);
    std::printf(
        "%-11s   ours before its proof stage (local search alone): cost %.2f, %+.2f%% "
        "against the optimum's %.2f; the proof %s\n",
        "", p_ours->local_search_cost, 100.0 * (p_ours->local_search_cost / best.cost - 1.0),
        best.cost, p_ours->proved ? "proved its tour optimal" : "did not finish");
    char row[400];
    std::snprintf(row, sizeof row,
                  "%-11s | ours %6.2f s | paper's method %6.2f s | exhaustive %7.2f s (%zu tours "
                  "checked, %s) | "
                  "arcs planned: ours %zu, paper %zu of %zu | paper: %.0f min and %.0f min",
                  pr.scene, s_ours, s_paper, s_truth, best.tours_checked,
                  best.status == tour::TourStatus::kOptimal ? "proved" : "budget spent",
                  p_ours->arcs_planned, p_paper->arcs_planned, p_paper->arcs_full_graph,
                  pr.minutes_ours, pr.minutes_truth);
    table2.push_back(row);
    out["scenes"].push_back({{"scene", scene},
                             {"ours",
                              {{"length", p_ours->length},
                               {"cost", p_ours->cost},
                               {"stops", p_ours->stops.size()},
                               {"seconds", s_ours},
                               {"arcs_planned", p_ours->arcs_planned},
                               {"local_search_cost", p_ours->local_search_cost},
                               {"proved_optimal", p_ours->proved},
                               {"proof_tours_checked", p_ours->proof_tours_checked}}},
                             {"paper_method",
                              {{"length", p_paper->length},
                               {"cost", p_paper->cost},
                               {"stops", p_paper->stops.size()},
                               {"seconds", s_paper},
                               {"arcs_planned", p_paper->arcs_planned}}},
                             {"exhaustive",
                              {{"length", best_eval.length},
                               {"cost", best.cost},
                               {"stops", best.nodes.size()},
                               {"seconds", s_truth},
                               {"proved", best.status == tour::TourStatus::kOptimal},
                               {"tours_checked_with_bnb", best.tours_checked},
                               {"valid_tours", all_count},
                               {"valid_tours_complete", all_done}}},
                             {"arcs_full_graph", p_paper->arcs_full_graph},
                             {"paper_reference",
                              {{"ours", pr.ours},
                               {"truth", pr.truth},
                               {"stops", pr.stops},
                               {"minutes_ours", pr.minutes_ours},
                               {"minutes_truth", pr.minutes_truth}}}});
    if (!opt.out_dir.empty()) {
      auto png_ours = map_picture(*ours.job(), p_ours->drive);
      std::vector<PathPose> best_drive;
      {  // the exhaustive optimum's drive, from its own cache
        int at = 0;
        double yaw = sc->start.yaw;
        std::vector<int> seq = best.nodes;
        seq.push_back(0);
        for (int to : seq) {
          const auto arc = truth.oracle()->full_arc(at, yaw, to);
          for (const auto& p : arc->path) best_drive.push_back(p);
          at = to;
          yaw = arc->arrival.yaw;
        }
      }
      auto png_best = map_picture(*truth.job(), best_drive);
      if (png_ours.ok())
        (void)io::write_file_atomic(opt.out_dir + "/" + scene + "-ours.png", *png_ours, ow);
      if (png_best.ok())
        (void)io::write_file_atomic(opt.out_dir + "/" + scene + "-optimum.png", *png_best, ow);
      if (!all.empty()) {
        auto png = io::tour_cost_histogram_png(
            all, p_ours->cost, p_paper->cost,
            scene + ": costs of " + std::to_string(all.size()) + " valid tours");
        (void)io::write_file_atomic(opt.out_dir + "/" + scene + "-tour-costs.png",
                                    png.ok() ? std::move(png).value() : std::string(), ow);
      }
    }
  }
  std::printf("\nTable 2: runtimes\n");
  for (const auto& r : table2) std::printf("%s\n", r.c_str());
  if (!opt.out_dir.empty())
    if (auto s =
            io::write_file_atomic(opt.out_dir + "/paper_bench.json", json_text(out, 2) + "\n", ow);
        !s.ok())
      return s;
  return Status::Ok();
}

}  // namespace scantour::planner
