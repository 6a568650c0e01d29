// `deltasim size`: catalogues read and refused with file, line and entry; the search's best
// design against a brute-force loop of runs over the same combinations; pruning that removes no
// design the full runs find feasible; the file the same to the byte for any threads and shards;
// and a search without a feasible design.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "command_support.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/config/catalog.hpp"
#include "deltasim/output/study_table.hpp"
#include "deltasim/simulation/run_metrics.hpp"
#include "deltasim/simulation/run_result.hpp"
#include "deltasim/study/size.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::file_bytes;
using test::temp_file;

std::string default_case() { return test::source_path("cases/pick-and-place.toml"); }

std::string error_of(const std::string& text) {
  try {
    parse_catalog(text, "cat.toml");
  } catch (const CatalogError& e) {
    return e.what();
  }
  return "";
}

TEST(Catalog, TheBundledOnesReadAndEveryEntryFitsTheDefaultCase) {
  const Catalog motors = bundled_motor_catalog(), gearboxes = bundled_gearbox_catalog();
  EXPECT_EQ(motors.motors.size(), 5u);
  EXPECT_EQ(gearboxes.gearboxes.size(), 4u);
  for (const CatalogEntry& e : motors.motors) EXPECT_NO_THROW(load_case(default_case(), e.overrides())) << e.name;
  for (const CatalogEntry& e : gearboxes.gearboxes) EXPECT_NO_THROW(load_case(default_case(), e.overrides())) << e.name;
  // What the file says is what the entry sets.
  const CatalogEntry* lv400 = motors.motor("LV400");
  ASSERT_NE(lv400, nullptr);
  EXPECT_EQ(lv400->mass, 1.3);
  EXPECT_EQ(lv400->rotor_inertia, 3.4e-5);
  const CaseConfig c = load_case(default_case(), lv400->overrides());
  EXPECT_EQ(c.drive.motors[0].torque_constant, 0.085);
  EXPECT_EQ(c.drive.current_loop.current_limit, 45.0);
}

TEST(Catalog, BadEntriesAreNamedByFileLineAndName) {
  const std::string motor = "[[motor]]\nname = \"M1\"\nmass = 1\nresistance = 0.3\n";
  EXPECT_NE(error_of(motor).find("cat.toml:1: motor 'M1': missing required key inductance"), std::string::npos)
      << error_of(motor);
  EXPECT_NE(error_of("[[motor]]\nname = \"M1\"\nmass = 1\nresistanse = 0.3\n")
                .find("cat.toml:4: motor 'M1': resistanse: unknown key"),
            std::string::npos);
  const std::string gear =
      "[[gearbox]]\nname = \"G\"\nratios = [5, 5]\nmass = 1\nefficiency = 0.9\nviscous = 0\ncoulomb = 0\n"
      "inertia = 0\nrated_torque = 10\npeak_torque = 20\n";
  EXPECT_NE(error_of(gear).find("cat.toml:3: gearbox 'G': ratios: 5 is offered twice"), std::string::npos)
      << error_of(gear);
  std::string twice = gear;
  for (std::size_t at; (at = twice.find("[5, 5]")) != std::string::npos;) twice.replace(at, 6, "[5, 10]");
  EXPECT_NE(error_of(twice + twice).find("cat.toml:11: gearbox 'G': the name is taken"), std::string::npos)
      << error_of(twice + twice);
  EXPECT_NE(error_of("[[pump]]\nname = \"P\"\n").find("pump: unknown key"), std::string::npos);
  std::string many;
  for (std::size_t k = 0; k <= kMaxCatalogEntries; ++k) many += "[[gearbox]]\nname = \"g\"\n";
  EXPECT_NE(error_of(many).find("10001 gearbox entries, more than 10000"), std::string::npos);
  // An entry the case's own rules refuse: at its line, with the rule's words.
  const Catalog bundled = bundled_motor_catalog();
  std::string text = bundled.text;
  text.replace(text.find("resistance = 0.29"), 17, "resistance = -0.29");
  const std::string bad = temp_file("bad-motors.toml", text);
  SizeOptions o;
  o.motors = bad;
  try {
    size_study(default_case(), o);
    ADD_FAILURE() << "a negative resistance was accepted";
  } catch (const CatalogError& e) {
    EXPECT_NE(std::string(e.what()).find("bad-motors.toml:16: motor 'LV100': --set drive.motor.resistance=-0.29"),
              std::string::npos)
        << e.what();
  }
}

TEST(Catalog, ACaseNamesEntriesInsteadOfTheirNumbers) {
  const Catalog motors = bundled_motor_catalog(), gearboxes = bundled_gearbox_catalog();
  std::vector<std::string> numbers = motors.motor("LV400")->overrides();
  for (const std::string& x : gearboxes.gearbox("PG60")->overrides()) numbers.push_back(x);
  const CaseConfig by_numbers = load_case(default_case(), numbers);
  const CaseConfig by_name = load_case(default_case(), {"drive.motor.catalog=LV400", "drive.gearbox.catalog=PG60"});
  EXPECT_EQ(by_name.drive.motors, by_numbers.drive.motors);
  EXPECT_EQ(by_name.drive.gearboxes, by_numbers.drive.gearboxes);
  EXPECT_EQ(by_name.drive.current_loop.current_limit, by_numbers.drive.current_loop.current_limit);
  EXPECT_EQ(run_in_memory(by_name).summary.stats.steps, run_in_memory(by_numbers).summary.stats.steps);
  // One's own file, relative to the case; and the mistakes, each at its key.
  const std::string own = temp_file("own-motors.toml", motors.text);
  std::ifstream in(default_case());
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string with_file = temp_file("named.toml", text + "\n[drive.motor]\ncatalog = \"LV750\"\n");
  EXPECT_EQ(load_case(with_file, {"drive.catalog_file=\"own-motors.toml\""}).drive.motors[0].torque_constant, 0.11);
  auto error_of_case = [](const std::vector<std::string>& o) {
    try {
      load_case(default_case(), o);
    } catch (const CaseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of_case({"drive.motor.catalog=LV401"}).find("no motor named \"LV401\""), std::string::npos);
  EXPECT_NE(
      error_of_case({"drive.motor.catalog=LV400", "drive.motor.resistance=0.3"}).find("given with drive.motor.catalog"),
      std::string::npos);
  EXPECT_NE(error_of_case({"drive.catalog_file=\"none.toml\""}).find("names no entry"), std::string::npos);
  EXPECT_NE(
      error_of_case({"drive.motor.catalog=LV400", "drive.catalog_file=\"missing.toml\""}).find("drive.catalog_file"),
      std::string::npos);
}

TEST(Size, OptionsTheCataloguesCannotMeetAreRefused) {
  SizeOptions o;
  o.ratios = {7};
  EXPECT_THROW(size_study(default_case(), o), CatalogError);  // no gearbox offers 7:1
  o.ratios = {};
  o.objective = "colour";
  EXPECT_THROW(size_study(default_case(), o), StudyError);
  std::string text = bundled_motor_catalog().text;
  text.replace(text.find("price = 210\n"), 12, "");
  o.motors = temp_file("no-price.toml", text);
  o.objective = "price";
  try {
    size_study(default_case(), o);
    ADD_FAILURE();
  } catch (const CatalogError& e) {
    EXPECT_NE(std::string(e.what()).find("'LV100' has no price"), std::string::npos) << e.what();
  }
  EXPECT_THROW(size_study(test::source_path("cases/report-pd.toml"), SizeOptions{}), StudyError);  // no drives
}

TEST(Size, WhatTheSearchChoosesOrReadsIsNeitherOverriddenNorOverwritten) {
  const std::string size = "size " + default_case() + " -q -o " + testing::TempDir() + "/guard.h5 ";
  for (const auto& [args, words] : std::vector<std::pair<std::string, std::string>>{
           {"--set drive.motor.resistance=5", "the search sets drive.motor.resistance for each design"},
           {"--vary drive.gearbox.ratio=10,50", "the search sets drive.gearbox.ratio for each design"},
           {"--set drive.motor.catalog=LV400", "the search chooses the motor"},
           {"--vary robot.platform_mass=0.5,-1",
            "size: --vary: --set robot.platform_mass=-1: robot.platform_mass: must be positive"},
           {"--ratios 0x32", "expected auto or positive numbers"}}) {
    const test::CommandResult r = test::run_deltasim(size + args + (args.find("--ratios") == 0 ? "" : " --ratios 50"));
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(words), std::string::npos) << args << "\n" << r.output;
  }
  // The catalogues are inputs: -o and --csv never replace them.
  const std::string motors = temp_file("guarded-motors.toml", bundled_motor_catalog().text);
  for (const std::string& args : {"--motors " + motors + " -o " + motors, "--motors " + motors + " --csv " + motors}) {
    const test::CommandResult r =
        test::run_deltasim("size " + default_case() + " -q --ratios 50 " + args +
                           (args.find("--csv") != std::string::npos ? " -o " + testing::TempDir() + "/g2.h5" : ""));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_EQ(file_bytes(motors), bundled_motor_catalog().text) << args;
  }
}

TEST(Size, TheBestDesignIsTheBruteForceLoopsBest) {
  // Three motors on one gearbox at three ratios: the search against every combination run alone.
  SizeOptions o;
  o.ratios = {16, 32, 50};
  std::string gears = bundled_gearbox_catalog().text;
  gears = gears.substr(0, gears.find("[[gearbox]]\nname = \"PG80\""));  // PG40 and PG60
  o.gearboxes = temp_file("two-gears.toml", gears);
  SweepOptions sweep;
  sweep.wall_time = false;
  const std::string out = testing::TempDir() + "/size-small.h5";
  const SweepSummary s = size_to_file(default_case(), o, out, sweep);
  ASSERT_TRUE(s.complete);
  ASSERT_FALSE(s.ranking.empty());
  const Catalog motors = bundled_motor_catalog(), gearboxes = parse_catalog(gears, "two-gears.toml");
  std::tuple<double, double, std::string> best{INFINITY, 0, ""};  // mass, -margin, name
  int feasible = 0;
  for (const CatalogEntry& m : motors.motors)
    for (const CatalogEntry& g : gearboxes.gearboxes)
      for (double r : o.ratios) {
        std::vector<std::string> set = m.overrides();
        for (const std::string& x : g.overrides()) set.push_back(x);
        set.push_back("drive.gearbox.ratio=" + std::to_string(r));
        RunResult run;
        try {
          run = run_in_memory(load_case(default_case(), set));
        } catch (const InputError&) {
          continue;  // a start the motor cannot hold
        }
        if (!run.summary.complete || !run.summary.feasible) continue;
        ++feasible;
        const double mass = 3 * (m.mass + g.mass);
        const double margin = smallest_margin(metrics_of(run.summary));
        const auto candidate = std::make_tuple(mass, -margin, fmt::format("{} + {} {:g}:1", m.name, g.name, r));
        if (candidate < best) best = candidate;
      }
  EXPECT_EQ(static_cast<int>(s.ranking.size()), feasible);
  const RankedDesign& top = s.ranking.front();
  EXPECT_EQ(fmt::format("{} + {} {:g}:1", top.motor, top.gearbox, top.ratio), std::get<2>(best));
  EXPECT_EQ(top.objective, std::get<0>(best));
  EXPECT_EQ(top.smallest_margin, -std::get<1>(best));
}

TEST(Size, PruningRemovesNoDesignTheFullRunsFindFeasibleOnTheBundledSearch) {
  SweepOptions sweep;
  sweep.wall_time = false;
  const std::string pruned_file = testing::TempDir() + "/size-pruned.h5",
                    full_file = testing::TempDir() + "/size-full.h5";
  SizeOptions o;
  const SweepSummary pruned = size_to_file(default_case(), o, pruned_file, sweep);
  o.prune = false;
  const SweepSummary full = size_to_file(default_case(), o, full_file, sweep);
  auto names = [](const SweepSummary& s) {
    std::set<std::string> out;
    for (const RankedDesign& d : s.ranking) out.insert(fmt::format("{} {} {:g}", d.motor, d.gearbox, d.ratio));
    return out;
  };
  EXPECT_EQ(names(pruned), names(full));
  EXPECT_GT(full.runs, pruned.runs);  // and it did prune
}

TEST(Size, TheFileIsTheSameToTheByteForAnyThreadsOrShards) {
  SizeOptions o;
  o.ratios = {20, 40};
  SweepOptions one;
  one.wall_time = false;
  one.threads = 1;
  SweepOptions two = one;
  two.threads = 2;
  const std::string a = testing::TempDir() + "/size-j1.h5", b = testing::TempDir() + "/size-j2.h5";
  size_to_file(default_case(), o, a, one);
  size_to_file(default_case(), o, b, two);
  EXPECT_EQ(file_bytes(a), file_bytes(b));
  std::vector<std::string> shards;
  for (long k = 0; k < 3; ++k) {
    SweepOptions s = one;
    s.shard = {k, 3};
    shards.push_back(testing::TempDir() + "/size-shard" + std::to_string(k) + ".h5");
    size_to_file(default_case(), o, shards.back(), s);
  }
  const std::string merged = testing::TempDir() + "/size-merged.h5";
  const SweepSummary m = merge_study_files(shards, merged);
  EXPECT_FALSE(m.ranking.empty());
  EXPECT_EQ(file_bytes(merged), file_bytes(a));
}

TEST(Size, ASearchWithoutAFeasibleDesignSaysWhichComeNearestAndExitsOne) {
  std::ifstream in(default_case());
  std::string text((std::istreambuf_iterator<char>(in)), {});
  // A tracking accuracy no drive of the catalogue reaches (the plan has no tracking error).
  const std::string strict = temp_file("strict.toml", text + "\n[requirements]\ntracking_error = 1e-7\n");
  const auto r = test::run_deltasim("size " + strict + " -q --ratios 32 -o " + testing::TempDir() + "/strict.h5");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("no design is feasible; the nearest"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tracking_error"), std::string::npos) << r.output;
  // And where every plan already fails: exit 1 before simulating, naming the nearest.
  const std::string heavy = temp_file("heavy.toml", text + "\n[requirements]\nmargin = 50\n");
  const auto h = test::run_deltasim("size " + heavy + " -q -o " + testing::TempDir() + "/heavy.h5");
  EXPECT_EQ(h.code, 1) << h.output;
  EXPECT_NE(h.output.find("no design is feasible: every one of the 160 combinations fails"), std::string::npos)
      << h.output;
}

}  // namespace
}  // namespace deltasim
