#pragma once
// A workspace map in its HDF5 file (docs/workspace.md): the grid axes, the reachable region and
// the fields on it, with the case and the figures of the map as root attributes.
#include "deltasim/analysis/workspace_map.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/simulation/case.hpp"

namespace deltasim {

/// Writes `map` of `config`'s robot into `file` (not closed). Throws OutputError.
void write_workspace(Hdf5File& file, const CaseConfig& config, const WorkspaceMap& map);

}  // namespace deltasim
