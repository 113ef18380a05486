// The tail-angle, link-angle and cam-joint models and their effects (registry_parts.h).
#include "fitbench/models/cam_joint.h"
#include "fitbench/models/effects/link_bias.h"
#include "fitbench/models/effects/link_cam_law.h"
#include "fitbench/models/effects/link_harmonic.h"
#include "fitbench/models/effects/link_saturation.h"
#include "fitbench/models/effects/tail_bias.h"
#include "fitbench/models/effects/tail_cam_law.h"
#include "fitbench/models/effects/tail_harmonic.h"
#include "fitbench/models/effects/tail_saturation.h"
#include "fitbench/models/link_harmonics.h"
#include "fitbench/models/registry.h"
#include "fitbench/models/tail_sine.h"
#include "registry_parts.h"

namespace fitbench::models::registry_parts {

void tail_and_links(Registry& r, Phase phase) {
  if (phase == Phase::kModels) {
    r.add<TailSine>();
    r.add<LinkHarmonics>();
    r.add<CamJoint>();
    return;
  }
  r.add_effect<TailBias>();
  r.add_effect<TailHarmonic<2>>();
  r.add_effect<TailHarmonic<3>>();
  r.add_effect<TailCamLaw>();
  r.add_effect<TailSaturation>();
  r.add_effect<LinkBias>();
  r.add_effect<LinkHarmonic<2>>();
  r.add_effect<LinkHarmonic<3>>();
  r.add_effect<LinkCamLaw>();
  r.add_effect<LinkSaturation>();
}

}  // namespace fitbench::models::registry_parts
