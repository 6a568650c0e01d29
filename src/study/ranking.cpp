#include "deltasim/study/ranking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "deltasim/output/hdf5_writer.hpp"

namespace deltasim {

double smallest_margin(const RunMetrics& m) {
  double least = std::numeric_limits<double>::quiet_NaN();
  for (const Vec3* v : {&m.rated_torque_margin, &m.peak_torque_margin, &m.supply_margin, &m.shaft_speed_margin,
                        &m.gearbox_rated_torque_margin, &m.gearbox_peak_torque_margin})
    for (int i = 0; i < 3; ++i)
      if (std::isfinite((*v)[i]) && !(least <= (*v)[i])) least = (*v)[i];
  return least;
}

namespace {

std::string label_of(const StudyPoint& p, const std::string& name) {
  for (const auto& [n, label] : p.labels)
    if (n == name) return label;
  return "";
}

std::vector<std::pair<std::string, std::string>> varied_of(const StudyPoint& p, const SizeSpec& z) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [key, value] : p.values)
    if (std::find(z.varied.begin(), z.varied.end(), key) != z.varied.end()) out.emplace_back(key, value);
  return out;
}

/// NaN (nothing known) orders below every number, so that the sorts' order is total.
double ordered(double x) { return std::isnan(x) ? -std::numeric_limits<double>::infinity() : x; }

double ratio_of(const StudyPoint& p) {
  for (const auto& [key, value] : p.values)
    if (key == "drive.gearbox.ratio") return std::stod(value);
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::vector<RankedDesign> rank_designs(const StudyDefinition& study, const std::vector<StudyPoint>& points,
                                       const std::vector<std::optional<RunMetrics>>& rows) {
  std::vector<RankedDesign> out;
  if (!study.size) return out;
  const SizeSpec& z = *study.size;
  for (std::size_t k = 0; k < rows.size() && k < points.size(); ++k) {
    if (!rows[k] || rows[k]->status != 0 || rows[k]->feasible != 1) continue;
    const RunMetrics& m = *rows[k];
    RankedDesign d;
    d.run = k;
    d.motor = label_of(points[k], "motor");
    d.gearbox = label_of(points[k], "gearbox");
    d.ratio = ratio_of(points[k]);
    d.varied = varied_of(points[k], z);
    d.smallest_margin = smallest_margin(m);
    d.limiting = m.limiting;
    if (z.objective == "mass")
      d.objective = z.mass.at(k);
    else if (z.objective == "price")
      d.objective = z.price.at(k);
    else if (z.objective == "rotor_inertia")
      d.objective = z.rotor_inertia.at(k);
    else if (z.objective == "temperature")
      d.objective = m.steady_state_winding_temperature.maxCoeff();
    else
      d.objective = d.smallest_margin;
    out.push_back(std::move(d));
  }
  // Smaller is better, but for the margin; then the larger margin, then the earlier row (a total
  // order: std::sort, whose result does not depend on the order it was given).
  const bool larger = z.objective == "margin";
  std::sort(out.begin(), out.end(), [larger](const RankedDesign& a, const RankedDesign& b) {
    const double oa = ordered(a.objective), ob = ordered(b.objective);
    if (oa != ob) return larger ? oa > ob : oa < ob;
    const double ma = ordered(a.smallest_margin), mb = ordered(b.smallest_margin);
    return ma != mb ? ma > mb : a.run < b.run;
  });
  return out;
}

std::vector<RankedDesign> nearest_designs(const StudyDefinition& study, const std::vector<StudyPoint>& points,
                                          const std::vector<std::optional<RunMetrics>>& rows) {
  std::vector<RankedDesign> out;
  if (!study.size) return out;
  for (std::size_t k = 0; k < rows.size() && k < points.size(); ++k) {
    if (!rows[k] || rows[k]->status != 0 || rows[k]->feasible == 1) continue;
    RankedDesign d;
    d.run = k;
    d.motor = label_of(points[k], "motor");
    d.gearbox = label_of(points[k], "gearbox");
    d.ratio = ratio_of(points[k]);
    d.varied = varied_of(points[k], *study.size);
    d.smallest_margin = smallest_margin(*rows[k]);
    d.objective = d.smallest_margin;
    d.limiting = rows[k]->limiting;
    out.push_back(std::move(d));
  }
  std::sort(out.begin(), out.end(), [](const RankedDesign& a, const RankedDesign& b) {
    const double ma = ordered(a.smallest_margin), mb = ordered(b.smallest_margin);
    return ma != mb ? ma > mb : a.run < b.run;
  });
  return out;
}

void write_ranking(Hdf5File& file, const SizeSpec& size, const std::vector<RankedDesign>& ranking) {
  const std::size_t n = ranking.size();
  std::vector<double> run, ratio, objective, margin;
  std::vector<std::string> motor, gearbox, limiting;
  for (const RankedDesign& d : ranking) {
    run.push_back(static_cast<double>(d.run));
    ratio.push_back(d.ratio);
    objective.push_back(d.objective);
    margin.push_back(d.smallest_margin);
    motor.push_back(d.motor);
    gearbox.push_back(d.gearbox);
    limiting.push_back(d.limiting);
  }
  static const std::map<std::string, std::string> kUnits{
      {"mass", "kg"}, {"price", "1"}, {"rotor_inertia", "kg m^2"}, {"temperature", "degC"}, {"margin", "1"}};
  file.write_table("ranking/run", run, n, 1, {"run"}, {"1"}, true);
  file.write_strings("ranking/motor", motor);
  file.write_strings("ranking/gearbox", gearbox);
  file.write_table("ranking/ratio", ratio, n, 1, {"N"}, {"1"});
  file.write_table("ranking/objective", objective, n, 1, {size.objective}, {kUnits.at(size.objective)});
  file.write_table("ranking/smallest_margin", margin, n, 1, {"limit / need"}, {"1"});
  file.write_strings("ranking/limiting", limiting);
  file.write_strings("pruned", size.pruned);
  file.set_root_attribute("objective", size.objective);
  file.set_root_attribute("feasible_designs", static_cast<long long>(n));
  file.set_root_attribute("candidates", static_cast<long long>(size.candidates));
  file.set_root_attribute("pruned_designs", static_cast<long long>(size.pruned.size()));
}

}  // namespace deltasim
