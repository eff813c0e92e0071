// Loads a scan and its scenario with an installed scantour and checks that they fit.
#include <iostream>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/version.hpp"
#include "scantour/io/scenario_io.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: consumer SCAN SCENARIO\n";
    return 2;
  }
  auto cloud = scantour::cloud::load_cloud(argv[1]);
  if (!cloud.ok()) {
    std::cerr << cloud.status().message() << "\n";
    return 1;
  }
  auto scenario = scantour::io::read_scenario(argv[2]);
  if (!scenario.ok()) {
    std::cerr << scenario.status().message() << "\n";
    return 1;
  }
  const auto fits = scenario->validate_against(cloud->bounds, 1.0);
  std::cout << "scantour " << scantour::kVersion << ": " << cloud->stats.kept << " points, "
            << scenario->pois.size() << " POIs, " << (fits.ok() ? "fits" : fits.message()) << "\n";
  return fits.ok() ? 0 : 1;
}
