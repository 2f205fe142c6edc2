// A test's summary: the numbers summary.json gives (E, Poisson's ratio, peak, crack initiation and
// damage with their estimators' spread, cracks by type and kind, the Brazilian split), each with
// its definition, and the values no elastic solid can have named as implausible.
#pragma once

#include <nlohmann/json.hpp>

#include "core/world.h"
#include "lab/platen_test.h"

namespace bpm2d {

/// summary.json's test keys (particles, youngs_modulus_GPa, ...); lab/experiment.h
/// experiment_summary adds the experiment's own.
nlohmann::json summary_json(const World& w, const PlatenTestResult& r);

}  // namespace bpm2d
