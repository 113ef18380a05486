#pragma once
// The registry's lines (registry.cc), one translation unit per family of models: registering a model
// or an effect compiles all of its Jet code, which under the sanitizers took over two minutes for the
// one unit that held them all, at the end of the build while the other core idled. Each part adds its
// models in the models phase and their effects in the effects phase; Registry::instance() runs every
// part for the models first, then for the effects. Adding a model or an effect: one line in its
// family's part.
namespace fitbench::models {

class Registry;

namespace registry_parts {

enum class Phase { kModels, kEffects };

void drag_and_decay(Registry& r, Phase phase);  // registry_drag_decay.cc
void tail_and_links(Registry& r, Phase phase);  // registry_tail_links.cc
void ipmc(Registry& r, Phase phase);            // registry_ipmc.cc
void swimmer(Registry& r, Phase phase);         // registry_swimmer.cc

}  // namespace registry_parts
}  // namespace fitbench::models
