// The schema of [input]: the torque input of each motor (hold, constant, sinusoid, pd, tracking,
// table), the keys each kind reads, and the sampled controller; a table's CSV file is read by
// torque_table.cpp.
#include <set>

#include <fmt/format.h>

#include "case_schema.hpp"
#include "torque_table.hpp"

namespace deltasim::case_reader {

void read_input(Section s, InputConfig& in, const std::filesystem::path& base_dir) {
  const std::vector<std::pair<std::string, InputKind>> kinds = name_pairs(kInputKindNames);
  const auto kind_names = s.per_motor_string("kind").value_or(std::array<std::string, 3>{"hold", "hold", "hold"});
  std::set<InputKind> used;
  for (int i = 0; i < 3; ++i) {
    in.motors[i].kind = s.pick("kind", kind_names[i], kinds);
    used.insert(in.motors[i].kind);
  }
  // Which kinds read which keys; a key given that no motor's kind reads is an error.
  const std::vector<std::pair<std::string, std::set<InputKind>>> users = {
      {"torque", {InputKind::constant}},
      {"offset", {InputKind::sinusoid, InputKind::pd}},
      {"amplitude", {InputKind::sinusoid, InputKind::pd}},
      {"frequency", {InputKind::sinusoid, InputKind::pd}},
      {"phase", {InputKind::sinusoid, InputKind::pd}},
      {"kp", {InputKind::pd, InputKind::tracking}},
      {"kd", {InputKind::pd, InputKind::tracking}},
      {"feedforward", {InputKind::pd, InputKind::tracking}},
      {"file", {InputKind::table}}};
  for (const auto& [key, readers] : users) {
    if (!s.given(key)) continue;
    bool read = false;
    for (InputKind k : readers) read = read || used.count(k);
    if (!read) s.fail(key, fmt::format("is not used by input kind {}", kind_names[0]), {"input.kind"});
  }
  auto assign = [&](const std::string& key, double MotorInputConfig::*field) {
    if (auto v = s.per_motor(key, std::array<double, 3>{in.motors[0].*field, in.motors[1].*field, in.motors[2].*field}))
      for (int i = 0; i < 3; ++i) in.motors[i].*field = (*v)[i];
  };
  assign("torque", &MotorInputConfig::torque);
  assign("offset", &MotorInputConfig::offset);
  assign("amplitude", &MotorInputConfig::amplitude);
  assign("frequency", &MotorInputConfig::frequency);
  assign("phase", &MotorInputConfig::phase);
  assign("kp", &MotorInputConfig::kp);
  assign("kd", &MotorInputConfig::kd);
  if (s.has("offset"))
    for (auto& m : in.motors) m.offset_given = true;
  if (auto ff = s.boolean("feedforward"))
    for (auto& m : in.motors) m.feedforward = *ff;
  for (int i = 0; i < 3; ++i) {
    const MotorInputConfig& m = in.motors[i];
    if (m.frequency < 0) s.fail("frequency", "must not be negative");
    if ((m.kind == InputKind::pd || m.kind == InputKind::tracking) && (!(m.kp >= 0) || !(m.kd >= 0)))
      s.fail(m.kp < 0 ? "kp" : "kd", "must not be negative");
    s.check_range("torque", m.torque, -1e6, 1e6, "N m");
    s.check_range("offset", m.offset, -1e6, 1e6, "(N m or rad)");
    s.check_range("amplitude", m.amplitude, -1e6, 1e6, "(N m or rad)");
    s.check_range("frequency", m.frequency, 0, 1e5, "Hz");
    s.check_range("kp", m.kp, 0, kMaxStiffness, "N m/rad");
    s.check_range("kd", m.kd, 0, kMaxDamping, "N m s/rad");
  }
  in.sample_rate = s.number("sample_rate", in.sample_rate);
  if (!(in.sample_rate >= 0)) s.fail("sample_rate", "must not be negative (0: continuous-time control)");
  if (in.sample_rate > 0 && !used.count(InputKind::pd) && !used.count(InputKind::tracking))
    s.fail("sample_rate", "sampled control applies to the feedback kinds pd and tracking", {"input.kind"});
  if (in.sample_rate > 1e6) s.fail("sample_rate", "must be at most 1 MHz");
  if (used.count(InputKind::table)) {
    auto file = s.string("file");
    if (!file) s.fail("file", "missing required key (input kind table)", {"input.kind"});
    std::filesystem::path p(*file);
    if (p.is_relative()) p = base_dir / p;
    TorqueTable table;
    try {
      table = read_torque_table(p);
    } catch (const TorqueTableFileError& e) {
      s.fail("file", e.what());  // the file as a whole: named at the key that gave its path
    }
    in.table_file = p.string();
    for (int i = 0; i < 3; ++i) {
      in.motors[i].table_time = table.time;
      in.motors[i].table_torque = table.torque[i];
    }
  } else {
    s.string("file");
  }
  s.finish();
}

}  // namespace deltasim::case_reader
