// Embedding scantour in a survey-vehicle workflow: plan the re-scan drive of a scenario on the
// last scan, report progress, write the files for the driver, and act on a partial plan.
//   survey_plan SCAN SCENARIO OUT_DIR
#include <cstdio>

#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"

int main(int argc, char** argv) {
  if (argc != 4) return std::fprintf(stderr, "usage: survey_plan SCAN SCENARIO OUT_DIR\n"), 2;
  auto scenario = scantour::io::read_scenario(argv[2]);
  if (!scenario.ok()) return std::fprintf(stderr, "%s\n", scenario.status().message().c_str()), 1;
  scantour::PlannerOptions options;  // defaults: our solver, seed 1, two threads
  options.seed = 7;
  if (auto s = options.validate(); !s.ok())
    return std::fprintf(stderr, "%s\n", s.message().c_str()), 2;
  scantour::Planner planner(*scenario, options);
  planner.set_progress([](const std::string& stage, double f) {
    std::fprintf(stderr, "\r%-8s %3.0f%%", stage.c_str(), 100 * f);
    return true;  // return false to cancel, e.g. when the operator presses stop
  });
  auto plan = planner.plan(argv[1]);
  if (!plan.ok()) return std::fprintf(stderr, "\n%s\n", plan.status().message().c_str()), 1;
  if (auto s = write_plan(*plan, *planner.job(), argv[3], scantour::io::Overwrite::kYes); !s.ok())
    return std::fprintf(stderr, "\n%s\n", s.message().c_str()), 1;
  std::printf("\n%zu stops, %.1f m, tour %s in %.2f s (tour stage %.2f s)\n", plan->stops.size(),
              plan->length, scantour::tour::to_string(plan->tour_status), plan->seconds.total,
              plan->seconds.tour);
  for (const auto& u : plan->unobserved)  // the rest of the plan is still good to drive
    std::printf("POI %s needs another visit: %s\n", u.id.c_str(), u.message.c_str());
  return plan->complete() ? 0 : 3;
}
