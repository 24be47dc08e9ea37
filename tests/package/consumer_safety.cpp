// Builds against toothprep::safety from an installed package: the safety headers, and FCL linked through
// the component's dependencies.
#include <toothprep/safety/collision_world.hpp>
#include <toothprep/safety/plan_safety.hpp>
#include <toothprep/version.hpp>

#include <cstdio>

int main() {
  // An empty verdict is never safe: no robot program without checks.
  const toothprep::safety::PlanSafety none;
  if (none.safe()) return 1;
  fcl::Cylinderd bur(0.5, 4.0);
  bur.computeLocalAABB();  // compiled FCL code: links only when the component brings libfcl
  if (bur.computeVolume() < 3.14 || bur.computeVolume() > 3.15) return 1;  // π 0.5² 4
  std::printf("toothprep safety consumer ok (%s)\n", TOOTHPREP_VERSION_STRING);
  return 0;
}
