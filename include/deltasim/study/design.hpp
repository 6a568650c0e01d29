#pragma once
// A study's design of experiments: the points a study definition stands for.
#include <string>
#include <vector>

#include "deltasim/study/study_file.hpp"

namespace deltasim {

/// Every point, in study order: the grid (first axis slowest), then the zipped groups, then the
/// random samples, nested in that order. The same definition always gives the same points.
std::vector<StudyPoint> expand_study(const StudyDefinition& study);
/// The varied keys, in the order the points list them.
std::vector<std::string> varied_keys(const StudyDefinition& study);
/// The named zip groups, in the order the points list their labels.
std::vector<std::string> label_names(const StudyDefinition& study);

}  // namespace deltasim
