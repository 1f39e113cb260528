#include "error.h"
#include "sweep.h"

namespace pmlab {

const std::vector<ParamDef>& scene_sweep_params() {
  static const std::vector<ParamDef> defs = {
      {"repetitions", ParamType::integer, ParamRole::build, "3"},
      {"threads", ParamType::integer, ParamRole::build, "0"}};
  return defs;
}
std::unique_ptr<SweepKind> make_scene_sweep() {
  throw UsageError("scene sweeps: not yet");
}

}  // namespace pmlab
