#include "compare_harness.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "deltasim/compare/compare_runs.hpp"
#include "run_file_edits.hpp"

namespace deltasim::fuzz {
namespace {

namespace fs = std::filesystem;

/// The seed run's bytes and a private directory for the two edited copies, made once.
struct Workspace {
  std::vector<char> seed;
  fs::path dir, run, reference;
  Workspace() {
    std::ifstream in(std::string(DELTASIM_SOURCE_DIR) + "/tests/reference/report-pd-lumped-index1.h5",
                     std::ios::binary);
    seed.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (seed.empty()) {
      std::fputs("compare harness: cannot read the seed run tests/reference/report-pd-lumped-index1.h5\n", stderr);
      std::abort();
    }
    // Memory-backed when there is one: two files are rewritten per input.
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    dir = base / ("deltasim-compare-fuzz-" + std::to_string(getpid()));
    fs::create_directories(dir);
    run = dir / "run.h5";
    reference = dir / "reference.h5";
  }
  ~Workspace() {
    std::error_code ignored;
    fs::remove_all(dir, ignored);
  }
  void write_copies() const {
    for (const fs::path& p : {run, reference})
      std::ofstream(p, std::ios::binary | std::ios::trunc)
          .write(seed.data(), static_cast<std::streamsize>(seed.size()));
  }
};

void apply_edits(const Workspace& w, const std::uint8_t* data, std::size_t size) {
  RunFileEditor run(w.run.string()), reference(w.reference.string());
  const std::vector<std::string> names = run.datasets();  // the same in both copies at the start
  constexpr std::size_t record = 12;
  for (std::size_t at = 0; at + record <= size && at < 16 * record; at += record) {
    const std::uint8_t* r = data + at;
    RunFileEditor& file = (r[0] & 1) ? reference : run;
    const std::string& name = names[r[1] % names.size()];
    const std::size_t index = r[2] | (static_cast<std::size_t>(r[3]) << 8);
    double value;
    std::memcpy(&value, r + 4, sizeof value);
    switch ((r[0] >> 1) % 8) {
      case 4:
        file.fill(name, value);
        break;
      case 5:
        file.remove(name);
        break;
      case 6:
        file.make_strings(name);
        break;
      case 7:
        file.resize(name, index % 204);
        break;  // the seed has 201 samples
      default:
        file.set_value(name, index, value);
        break;
    }
  }
}

bool all_finite(const std::vector<double>& values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

/// A pass must rest on finite numbers only: every compared column of both files and the band.
void check_pass(const CompareResult& result, const RunData& run, const RunData& reference) {
  for (const SignalVerdict& v : result.signals) {
    const std::string dataset = v.name.substr(0, v.name.rfind(':'));
    bool ok = all_finite(v.reference) && all_finite(v.tube.actual) && all_finite(v.tube.low) && all_finite(v.tube.high);
    for (const RunData* file : {&run, &reference}) {
      const auto it = file->series.find(dataset);
      ok = ok && it != file->series.end() && all_finite(it->second.values);
    }
    if (!ok) {
      std::fprintf(stderr, "compare harness: a pass compared a value that is not finite in %s\n", v.name.c_str());
      std::abort();
    }
  }
}

}  // namespace

void exercise_compare_input(const std::uint8_t* data, std::size_t size) {
  static const Workspace workspace;
  workspace.write_copies();
  apply_edits(workspace, data, size);
  try {
    const RunData run = read_run(workspace.run.string());
    const RunData reference = read_run(workspace.reference.string());
    const CompareResult result = compare_runs(run, reference, default_compare_options());
    (void)format_compare_summary(result);
    if (result.pass) check_pass(result, run, reference);
  } catch (const CompareError&) {
    // Rejected input (exit 2 in the CLI): a message, never a crash.
  }
}

}  // namespace deltasim::fuzz
