// The IPMC Bode models and their effects (registry_parts.h).
#include "fitbench/models/effects/bode_back_relaxation.h"
#include "fitbench/models/effects/bode_delay.h"
#include "fitbench/models/effects/bode_extra_pole.h"
#include "fitbench/models/effects/bode_second_mode.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_fin.h"
#include "fitbench/models/registry.h"
#include "registry_parts.h"

namespace fitbench::models::registry_parts {

void ipmc(Registry& r, Phase phase) {
  if (phase == Phase::kModels) {
    r.add<Ipmc>();
    r.add<IpmcFin>();
    return;
  }
  r.add_effect<BodeDelay<Ipmc>>();
  r.add_effect<BodeDelay<IpmcFin>>();
  r.add_effect<BodeExtraPole<Ipmc>>();
  r.add_effect<BodeExtraPole<IpmcFin>>();
  r.add_effect<BodeBackRelaxation<Ipmc>>();
  r.add_effect<BodeBackRelaxation<IpmcFin>>();
  r.add_effect<BodeSecondMode<Ipmc>>();
}

}  // namespace fitbench::models::registry_parts
