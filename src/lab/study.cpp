#include "lab/study.h"

#include <cmath>
#include <map>
#include <utility>

namespace bpm2d {

std::vector<double> study_series(const StudyPlan& plan) {
  return plan.series_values.empty() ? std::vector<double>{0.0} : plan.series_values;
}

std::vector<StudyRun> study_runs(const StudyPlan& plan) {
  std::vector<StudyRun> runs;
  const std::size_t n_series = study_series(plan).size();
  for (std::size_t si = 0; si < n_series; ++si)
    for (std::size_t xi = 0; xi < plan.x_values.size(); ++xi)
      for (int k = 0; k < plan.seeds; ++k) runs.push_back({si, xi, plan.first_seed + k});
  return runs;
}

Overrides study_overrides(const StudyPlan& plan, const StudyRun& run) {
  Overrides set;
  for (std::size_t k = 0; k < plan.x_keys.size(); ++k)
    set.emplace_back(plan.x_keys[k], plan.x_value(run.x, k));
  if (!plan.series_values.empty())
    for (const auto& k : plan.series_keys) set.emplace_back(k, plan.series_values[run.series]);
  return set;
}

std::vector<StudyPointStats> study_statistics(const StudyPlan& plan, const std::vector<StudyRun>& runs,
                                              const std::function<double(std::size_t, std::size_t)>& value) {
  std::map<std::pair<std::size_t, std::size_t>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < runs.size(); ++i) groups[{runs[i].series, runs[i].x}].push_back(i);
  std::vector<StudyPointStats> out;
  const std::size_t n_series = study_series(plan).size();
  for (std::size_t si = 0; si < n_series; ++si)
    for (std::size_t xi = 0; xi < plan.x_values.size(); ++xi) {
      const std::vector<std::size_t>& g = groups[{si, xi}];
      StudyPointStats p;
      p.series = si;
      p.x = xi;
      p.runs = g.size();
      for (std::size_t m = 0; m < plan.metrics.size(); ++m) {
        double mean = 0.0, var = 0.0;
        for (std::size_t i : g) mean += value(i, m);
        mean /= static_cast<double>(g.size());
        for (std::size_t i : g) var += std::pow(value(i, m) - mean, 2);
        p.mean.push_back(mean);
        p.sd.push_back(g.size() > 1 ? std::sqrt(var / static_cast<double>(g.size() - 1)) : 0.0);
      }
      out.push_back(std::move(p));
    }
  return out;
}

}  // namespace bpm2d
