// Finite values whose arithmetic overflows: refused by the config's bounds, or caught by the
// stage that would produce non-finite numbers.
#include "hostile_case.h"

namespace camsim::hostile {

void overflowCases(std::vector<Case>& v) {
  const std::pair<std::string, std::string> scene{"scene.yaml", kScene};
  const std::string render = "render scene.yaml --out out --set ";
  v.push_back({"camera_far_from_the_origin", "overflow", {scene}, render + "camera.position_m=[1e20,0,0]", 2,
               {"--set camera.position_m=[1e20,0,0]: camera.position_m"}});
}

}  // namespace camsim::hostile
